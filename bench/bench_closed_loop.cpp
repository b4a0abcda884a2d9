// Closed-loop aiming against the open-loop oracle, on the same corners of the same rigs.
// For each seed of a preset: pantilt calibrates from the sweep; then the live check
// (eval::check_aim: the sim camera renders every frame, a scripted board on a simulated clock)
// aims each of `targets` board corners at the principal point:
//  - oracle open-loop: the true axes and servo maps, one look (its floor: the servos' settling
//    scatter, a fresh draw each move);
//  - pantilt open-loop: the calibration, one look (pt_check's figures);
//  - pantilt closed-loop: the calibration, looking and correcting (capture/closed_loop.hpp)
//    until the corner is within the tolerance or the looks run out.
// Errors are measured by the camera (the corner found in the image, as pt_eval and pt_check
// measure them). Printed: RMSE px and mm, the ratio to the oracle's RMSE px, looks per target,
// the board's time per target at the check's settle (the scripted board moves at once: what the
// time is made of is the settling), the share within the tolerance; and the floor: the pixel a
// 0.5 us step moves the target, and the detector's noise.
//
//   build/release/bench/bench_closed_loop [seeds=5] [targets=20]
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "../tests/capture/scripted_link.hpp"
#include "bench_support.hpp"
#include "pantilt/capture/sim_camera.hpp"
#include "pantilt/eval/check.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/render/dataset_writer.hpp"

namespace {

using namespace pantilt;

struct Row {
  std::string name;
  bench::Rms px, mm;
  double looks = 0, time_s = 0;
  int within = 0, n = 0;
};

void add(Row& row, const eval::CheckResult& r, double tolerance_px) {
  for (std::size_t k = 0; k < r.outcomes.size(); ++k) {
    const eval::TargetOutcome& o = r.outcomes[k];
    row.px.add(o.pixel_error_px.norm());
    row.mm.add(o.error_m.norm() * 1e3);
    row.within += o.pixel_error_px.norm() <= tolerance_px ? 1 : 0;
    row.looks += r.looks[k];
    row.time_s += r.looks_s[k];
    ++row.n;
  }
}

eval::CheckResult run_check(const sim::Scenario& s, const PanTiltModel& model, eval::CheckOptions options) {
  capture::ScriptedLink link;
  const std::unique_ptr<capture::Camera> camera =
      capture::make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
  return eval::check_aim(link, *camera, model, render::dataset_rig(s), options);
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 5;
  const int targets = argc > 2 ? std::atoi(argv[2]) : 20;
  for (const char* preset : {"paper", "desk"}) {
    std::vector<Row> rows(5);
    rows[0].name = "oracle, open loop";
    rows[1].name = "pantilt, open loop";
    rows[2].name = "pantilt, closed: 0.5 px, 5 looks";
    rows[3].name = "pantilt, closed: 0.25 px, 8 looks";
    rows[4].name = "oracle, closed: 0.25 px, 8 looks";
    const std::vector<std::pair<double, int>> loops = {{0.5, 5}, {0.25, 8}};
    bench::Rms step_px;
    double detector_px = 0.0;
    for (int seed = 1; seed <= seeds; ++seed) {
      const sim::Scenario s = sim::scenario_by_name(preset, std::uint64_t(seed));
      detector_px = s.sensor.pixel_sigma_px;
      const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
      const PanTiltModel oracle = eval::method_model(eval::Method::oracle, s, input).model;
      const PanTiltModel pantilt = eval::method_model(eval::Method::pantilt, s, input).model;
      eval::CheckOptions options;
      options.max_targets = targets;
      const double kOpenTolerance = 0.5;  // the share within it, for comparison
      add(rows[0], run_check(s, oracle, options), kOpenTolerance);
      const eval::CheckResult open = run_check(s, pantilt, options);
      add(rows[1], open, kOpenTolerance);
      for (std::size_t l = 0; l < loops.size(); ++l) {
        options.closed_loop = capture::ClosedLoopOptions{loops[l].first, loops[l].second};
        add(rows[2 + l], run_check(s, pantilt, options), loops[l].first);
      }
      add(rows[4], run_check(s, oracle, options), loops[1].first);
      // The floor: how far one 0.5 us step of either servo moves the target at its aim.
      for (const eval::TargetOutcome& o : open.outcomes) {
        const Eigen::Matrix2d J = capture::pixel_per_pulse(pantilt, Eigen::Vector3d(0, 0, 1.5), o.pan_us, o.tilt_us);
        step_px.add(0.5 * J.col(0).norm());
        step_px.add(0.5 * J.col(1).norm());
      }
      std::fprintf(stderr, "\r%s: seed %d/%d", preset, seed, seeds);
    }
    std::fprintf(stderr, "\n");
    std::printf("\n%s: %d seeds x %d corners, measured by the camera; settle 0.5 s a look\n\n", preset, seeds, targets);
    std::printf("| aim | RMSE px | RMSE mm | RMSE px / oracle open loop | looks | board time s | within tolerance |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
      std::printf("| %s | %.3f | %.3f | %.2f | %.2f | %.2f | %.0f %% |\n", r.name.c_str(), r.px.value(), r.mm.value(),
                  r.px.value() / rows[0].px.value(), r.looks / r.n, r.time_s / r.n, 100.0 * r.within / r.n);
    }
    std::printf("\nfloor: a 0.5 us step moves a point 1.5 m ahead %.3f px (RMS over the aims and both servos); the detector's "
                "noise %.2f px\n",
                step_px.value(), detector_px);
  }
  return 0;
}
