// Aiming solvers on the paper's geometry: 10,000 targets made by forward kinematics from random
// pan (+-90 deg), tilt (+-45 deg) and range (0.45..8 m), so reachable by construction. For each
// solver: how often it succeeds, its iterations and final residual (measured once, untimed),
// and the time per solve (Google Benchmark), with the speed-up over the paper's
// Jacobian-transpose baseline measured in the same run. Prints a Markdown table at the end.
// Besides the three solvers, a row for newton's full three-dimensional search on its own (what
// newton falls back to where the pan equation gives no answer), and how often that happened;
// and a row for newton on the same rig with the paper preset's bending servo maps (curves over
// the whole travel: the pulses come from the maps' inverse).
//
//   build/release/bench/bench_aim [--benchmark_min_time=1 --benchmark_repetitions=5]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "pantilt/core/aim.hpp"
#include "pantilt/core/detail/aim_solvers.hpp"
#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/scenario.hpp"

namespace {

using pantilt::AimResult;
using pantilt::AimSolver;

constexpr int kTargets = 10000;
constexpr std::uint64_t kSeed = 2018;

const pantilt::PanTiltModel& model() {
  static const pantilt::PanTiltModel paper = pantilt::sim::paper_model();
  return paper;
}

/// Targets reachable within `rig`'s limits.
std::vector<Eigen::Vector3d> make_targets(const pantilt::PanTiltModel& rig) {
  std::mt19937_64 rng(kSeed);
  std::vector<Eigen::Vector3d> result;
  for (int i = 0; i < kTargets; ++i) {
    const double pan = pantilt::sim::uniform(rng, rig.pan_servo.min_rad(), rig.pan_servo.max_rad());
    const double tilt = pantilt::sim::uniform(rng, rig.tilt_servo.min_rad(), rig.tilt_servo.max_rad());
    const double range = pantilt::sim::uniform(rng, 0.45, 8.0);
    result.push_back(rig.world_from_camera(Eigen::Vector3d(0, 0, range), pan, tilt));
  }
  return result;
}

const std::vector<Eigen::Vector3d>& targets() {
  static const std::vector<Eigen::Vector3d> made = make_targets(model());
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

/// A row of the table: a solver, or newton's full search alone, and its targets.
struct Method {
  std::string name;
  AimResult (*solve)(const Eigen::Vector3d& target);
  const std::vector<Eigen::Vector3d>& (*targets)() = ::targets;
};

template <AimSolver solver>
AimResult aim_with(const Eigen::Vector3d& target) {
  pantilt::AimOptions options;
  options.solver = solver;
  return pantilt::aim(model(), target, options);
}

/// The paper's rig with the paper preset's true, bending servo maps.
const pantilt::PanTiltModel& bent_model() {
  static const pantilt::PanTiltModel bent = [] {
    pantilt::PanTiltModel m = model();
    const pantilt::PanTiltModel truth = pantilt::sim::paper_scenario(1).truth;
    m.pan_servo = truth.pan_servo;
    m.tilt_servo = truth.tilt_servo;
    return m;
  }();
  return bent;
}

AimResult newton_through_curves(const Eigen::Vector3d& target) { return pantilt::aim(bent_model(), target); }

/// The bending maps' angle limits differ a little from the straight ones: their own targets.
const std::vector<Eigen::Vector3d>& bent_targets() {
  static const std::vector<Eigen::Vector3d> made = make_targets(bent_model());
  return made;
}

AimResult full_search(const Eigen::Vector3d& target) {
  using namespace pantilt::aim_detail;
  return aim_newton_search(model(), Eigen::Vector3d::UnitZ(), target, pantilt::AimOptions{}, TurnPair{}, 0);
}

const std::vector<Method>& methods() {
  static const std::vector<Method> all{
      {"newton", aim_with<AimSolver::newton>},
      {"jacobian-transpose", aim_with<AimSolver::jacobian_transpose>},
      {"ideal", aim_with<AimSolver::ideal>},
      {"newton, full 3-D search only", full_search},
      {"newton, bending servo maps", newton_through_curves, bent_targets},
  };
  return all;
}

Accuracy measure(const Method& method) {
  Accuracy a;
  std::vector<double> residuals;
  for (const Eigen::Vector3d& target : method.targets()) {
    const AimResult r = method.solve(target);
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

void BM_Aim(benchmark::State& state, const Method& method) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(method.solve(method.targets()[i]));
    i = (i + 1) % method.targets().size();
  }
}

/// Keeps the console output and remembers the time per solve of each solver.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration) continue;
      // With --benchmark_repetitions, the fastest repetition: the least disturbed by the machine.
      const std::string name = run.run_name.function_name;
      const double ns = run.GetAdjustedRealTime();
      ns_per_solve[name] = ns_per_solve.count(name) ? std::min(ns_per_solve[name], ns) : ns;
    }
  }
  std::map<std::string, double> ns_per_solve;
};

}  // namespace

int main(int argc, char** argv) {
  for (const Method& method : methods()) {
    benchmark::RegisterBenchmark(("aim/" + method.name).c_str(), BM_Aim, method)->Unit(benchmark::kNanosecond);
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
  for (const Method& method : methods()) {
    const Accuracy a = measure(method);
    const double ns = reporter.ns_per_solve["aim/" + method.name];
    std::printf("| %s | %.2f %% | %.2f %% | %.2f %% | %.2f | %d | %.2g | %.2g | %.0f | %.1fx |\n",
                method.name.c_str(), 100.0 * a.ok / kTargets, 100.0 * a.below_1nm / kTargets,
                100.0 * a.below_1mm / kTargets, a.mean_iterations, a.max_iterations, a.median_residual_m,
                a.max_residual_m, ns, baseline_ns / ns);
  }
  int answered = 0;
  for (const Eigen::Vector3d& target : targets()) {
    int iterations = 0;
    answered += pantilt::aim_detail::aim_pan_equation(model(), Eigen::Vector3d::UnitZ(), target, pantilt::AimOptions{},
                                                      pantilt::aim_detail::TurnPair{}, iterations)
                    .has_value();
  }
  std::printf("\nnewton answered %d of the %d targets through the pan equation; the rest went to the full search.\n",
              answered, kTargets);
  return 0;
}
