// Aiming solvers on the paper's geometry: 10,000 targets made by forward kinematics from random
// pan (+-90 deg), tilt (+-45 deg) and range (0.45..8 m), so reachable by construction. For each
// solver: how often it succeeds, its iterations and final residual (measured once, untimed),
// and the time per solve (Google Benchmark), with the speed-up over the paper's
// Jacobian-transpose baseline measured in the same run. Prints a Markdown table at the end.
//
//   build/release/bench/bench_aim [--benchmark_min_time=2]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "pantilt/core/aim.hpp"
#include "pantilt/sim/presets.hpp"

namespace {

using pantilt::AimSolver;

constexpr int kTargets = 10000;
constexpr std::uint64_t kSeed = 2018;

const pantilt::PanTiltModeld& model() {
  static const pantilt::PanTiltModeld paper = pantilt::sim::paper_model();
  return paper;
}

const std::vector<Eigen::Vector3d>& targets() {
  static const std::vector<Eigen::Vector3d> made = [] {
    std::mt19937_64 rng(kSeed);
    std::vector<Eigen::Vector3d> result;
    for (int i = 0; i < kTargets; ++i) {
      const double pan = pantilt::sim::uniform(rng, model().pan_servo.min_rad(), model().pan_servo.max_rad());
      const double tilt = pantilt::sim::uniform(rng, model().tilt_servo.min_rad(), model().tilt_servo.max_rad());
      const double range = pantilt::sim::uniform(rng, 0.45, 8.0);
      result.push_back(model().world_from_camera(Eigen::Vector3d(0, 0, range), pan, tilt));
    }
    return result;
  }();
  return made;
}

struct Accuracy {
  int ok = 0;
  int below_1nm = 0;
  int below_1mm = 0;
  double mean_iterations = 0;
  int max_iterations = 0;
  double median_residual_m = 0;
  double max_residual_m = 0;
};

Accuracy measure(AimSolver solver) {
  Accuracy a;
  pantilt::AimOptions options;
  options.solver = solver;
  std::vector<double> residuals;
  for (const Eigen::Vector3d& target : targets()) {
    const pantilt::AimResult r = pantilt::aim(model(), target, options);
    a.ok += r.status == pantilt::AimStatus::ok;
    a.below_1nm += r.status == pantilt::AimStatus::ok && r.residual_m < 1e-9;
    a.below_1mm += r.status == pantilt::AimStatus::ok && r.residual_m < 1e-3;
    a.mean_iterations += double(r.iterations) / kTargets;
    a.max_iterations = std::max(a.max_iterations, r.iterations);
    residuals.push_back(r.residual_m);
  }
  std::sort(residuals.begin(), residuals.end());
  a.median_residual_m = residuals[residuals.size() / 2];
  a.max_residual_m = residuals.back();
  return a;
}

void BM_Aim(benchmark::State& state, AimSolver solver) {
  pantilt::AimOptions options;
  options.solver = solver;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pantilt::aim(model(), targets()[i], options));
    i = (i + 1) % targets().size();
  }
}

/// Keeps the console output and remembers the time per solve of each solver.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type == Run::RT_Iteration) ns_per_solve[run.benchmark_name()] = run.GetAdjustedRealTime();
    }
  }
  std::map<std::string, double> ns_per_solve;
};

}  // namespace

int main(int argc, char** argv) {
  const std::vector<AimSolver> solvers{AimSolver::newton, AimSolver::jacobian_transpose, AimSolver::ideal};
  for (const AimSolver solver : solvers) {
    benchmark::RegisterBenchmark((std::string("aim/") + pantilt::to_string(solver)).c_str(), BM_Aim, solver)
        ->Unit(benchmark::kNanosecond);
  }
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  const double baseline_ns = reporter.ns_per_solve["aim/jacobian-transpose"];
  std::printf("\n%d reachable targets on the paper's geometry (seed %llu), aiming from rest:\n\n", kTargets,
              static_cast<unsigned long long>(kSeed));
  std::printf("| solver | status ok | residual < 1e-9 m | residual < 1 mm | mean iterations | max iterations "
              "| median residual (m) | max residual (m) | ns per solve | speed-up vs jacobian-transpose |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (const AimSolver solver : solvers) {
    const Accuracy a = measure(solver);
    const double ns = reporter.ns_per_solve[std::string("aim/") + pantilt::to_string(solver)];
    std::printf("| %s | %.2f %% | %.2f %% | %.2f %% | %.2f | %d | %.2g | %.2g | %.0f | %.1fx |\n",
                pantilt::to_string(solver), 100.0 * a.ok / kTargets, 100.0 * a.below_1nm / kTargets,
                100.0 * a.below_1mm / kTargets, a.mean_iterations, a.max_iterations, a.median_residual_m,
                a.max_residual_m, ns, baseline_ns / ns);
  }
  return 0;
}
