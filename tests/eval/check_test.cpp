// The live check (eval/check.hpp) on the synthetic rig: the sim camera (rendered images, the
// true servos) and a scripted board on a simulated clock. Its figures, measured by the camera
// alone, must agree with pt_eval's truth-based ones (run_targeting) for the same calibration.
#include "pantilt/eval/check.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "capture/scripted_link.hpp"
#include "pantilt/capture/sim_camera.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/render/dataset_writer.hpp"

namespace pantilt::eval {
namespace {

/// Per seed, the check's and pt_eval's figures.
struct Figures {
  std::vector<Metrics> check, truth;
  std::vector<double> of(const std::vector<Metrics>& runs, double Metrics::*figure) const {
    std::vector<double> values;
    for (const Metrics& m : runs) values.push_back(m.*figure);
    return values;
  }
};

double mean(const std::vector<double>& v) {
  double sum = 0.0;
  for (const double x : v) sum += x;
  return sum / double(v.size());
}

double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double sum = 0.0;
  for (const double x : v) sum += (x - m) * (x - m);
  return std::sqrt(sum / double(v.size() - 1));
}

/// Calibrates each seed's sweep with pantilt's method, then measures the calibration twice: by
/// the truth (run_targeting, pt_eval's figures) and by the check through the sim camera.
Figures check_against_eval(const std::string& preset, int seeds, int max_targets) {
  Figures f;
  for (int seed = 1; seed <= seeds; ++seed) {
    // At half the image size: a quarter of the pixels to render, the same lens and rig.
    sim::Scenario s = sim::scenario_by_name(preset, std::uint64_t(seed));
    s.truth.camera = s.truth.camera.resized(0.5);
    const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
    const PanTiltModel model = method_model(Method::pantilt, s, input).model;
    const Metrics truth = metrics_of(run_targeting(s, model, rest_targets(input)));

    capture::ScriptedLink link;
    const std::unique_ptr<capture::Camera> camera =
        capture::make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
    CheckOptions options;
    options.max_targets = max_targets;
    const CheckResult checked = check_aim(link, *camera, model, render::dataset_rig(s), options);
    EXPECT_TRUE(checked.unseen.empty()) << preset << " seed " << seed << ": " << checked.unseen.size() << " unseen, first "
                                        << (checked.unseen.empty() ? "" : checked.unseen.front().reason);
    EXPECT_EQ(checked.metrics.failed, 0);
    // A working rig and its own calibration: nothing to warn of (no false alarm over 8 rigs).
    EXPECT_TRUE(checked.warnings.empty()) << preset << " seed " << seed << ": " << checked.warnings.front();
    // The settle time after each move, on the board's clock: no real time passed.
    EXPECT_GE(link.clock_s, options.settle_s * (checked.metrics.targets + 1));
    f.check.push_back(checked.metrics);
    f.truth.push_back(truth);
    const Metrics& c = checked.metrics;
    std::printf("%s seed %d: check %.3f px (%.3f, %.3f), %.3f mm (%.3f %.3f %.3f); eval %.3f px (%.3f, %.3f), %.3f mm (%.3f %.3f %.3f)\n",
                preset.c_str(), seed, c.rmse_px, c.mae_x_px, c.mae_y_px, c.rmse_mm, c.mae_x_mm, c.mae_y_mm, c.mae_z_mm,
                truth.rmse_px, truth.mae_x_px, truth.mae_y_px, truth.rmse_mm, truth.mae_x_mm, truth.mae_y_mm, truth.mae_z_mm);
  }
  return f;
}

/// The check's mean over the seeds within the seed-to-seed spread of pt_eval's figure (twice the
/// standard error of the difference of two means over `n` seeds each, with the larger of the
/// two spreads), or within `floor` when both are tiny.
void expect_agree(const Figures& f, double Metrics::*figure, double floor, const char* what) {
  const std::vector<double> check = f.of(f.check, figure);
  const std::vector<double> truth = f.of(f.truth, figure);
  const double spread = std::max(sd(check), sd(truth));
  const double allowed = std::max(floor, 2.0 * spread * std::sqrt(2.0 / double(check.size())));
  EXPECT_NEAR(mean(check), mean(truth), allowed) << what << ": check " << mean(check) << " +- " << sd(check) << ", eval "
                                                 << mean(truth) << " +- " << sd(truth);
}

/// What the aim does, seen by the camera and by the truth alike: where the corner lands in the
/// image, and across the view in 3D.
void expect_pointing_agrees(const Figures& f) {
  expect_agree(f, &Metrics::rmse_px, 0.15, "RMSE px");
  expect_agree(f, &Metrics::mae_x_px, 0.1, "MAE X px");
  expect_agree(f, &Metrics::mae_y_px, 0.1, "MAE Y px");
  expect_agree(f, &Metrics::mae_x_mm, 0.15, "MAE X mm");
  expect_agree(f, &Metrics::mae_y_mm, 0.15, "MAE Y mm");
}

TEST(Check, AgreesWithTheTruthOnTheRgbdPaperRig) {
  const Figures f = check_against_eval("paper", 4, 0);
  expect_pointing_agrees(f);
  // Along the view the two measure depth differently: pt_eval draws each corner's depth reading
  // with the sensor's noise (Kinect v2: about 2 mm at the board), the check fits the board's
  // plane to the rendered depth around the corner (as pt_calibrate does), which averages it.
  // The aim's own error along the ray is a small part of either.
  for (std::size_t k = 0; k < f.check.size(); ++k) {
    EXPECT_LT(f.check[k].mae_z_mm, 0.5 * f.truth[k].mae_z_mm);
    EXPECT_LT(f.check[k].rmse_mm, f.truth[k].rmse_mm);
  }
}

TEST(Check, AgreesWithTheTruthOnTheRgbDeskRig) {
  const Figures f = check_against_eval("desk", 4, 0);
  expect_pointing_agrees(f);
  expect_agree(f, &Metrics::rmse_mm, 0.3, "RMSE mm");
  expect_agree(f, &Metrics::mae_z_mm, 0.15, "MAE Z mm");
}

/// One check of `model` on the scenario through the sim camera and a scripted board.
CheckResult checked(const sim::Scenario& s, const PanTiltModel& model, CheckOptions options) {
  capture::ScriptedLink link;
  const std::unique_ptr<capture::Camera> camera =
      capture::make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
  return check_aim(link, *camera, model, render::dataset_rig(s), options);
}

// Looking again beats knowing the rig: over seeds, pantilt's calibration corrected by the camera
// lands the corners nearer the pixel than the true model aimed open-loop (whose floor is the
// servos' settling scatter), on the same corners; most targets within the tolerance.
TEST(Check, ClosedLoopLandsBelowTheOpenLoopOracle) {
  double closed_sum = 0.0, oracle_sum = 0.0;
  int looks = 0, within = 0, targets = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    sim::Scenario s = sim::scenario_by_name("paper", seed);
    s.truth.camera = s.truth.camera.resized(0.5);
    const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
    CheckOptions options;
    options.max_targets = 20;
    const Metrics oracle = checked(s, method_model(Method::oracle, s, input).model, options).metrics;
    const PanTiltModel model = method_model(Method::pantilt, s, input).model;
    options.closed_loop = capture::ClosedLoopOptions{};
    const CheckResult closed = checked(s, model, options);
    ASSERT_EQ(closed.metrics.targets, 20);
    for (std::size_t k = 0; k < closed.outcomes.size(); ++k) {
      looks += closed.looks[k];
      within += closed.outcomes[k].pixel_error_px.norm() <= options.closed_loop->tolerance_px ? 1 : 0;
    }
    targets += closed.metrics.targets;
    std::printf("seed %d: closed %.3f px (%.3f mm), oracle open-loop %.3f px\n", int(seed), closed.metrics.rmse_px,
                closed.metrics.rmse_mm, oracle.rmse_px);
    closed_sum += closed.metrics.rmse_px;
    oracle_sum += oracle.rmse_px;
  }
  std::printf("mean looks %.2f, within tolerance %d of %d\n", double(looks) / targets, within, targets);
  EXPECT_LT(closed_sum, 0.8 * oracle_sum);
  EXPECT_GT(within, targets * 3 / 4);
}

// A servo that stops moving mid-check (a wire off, a stalled gear) is told, not averaged into the
// figures as a poor calibration: the camera's corners stop following the pan aims.
TEST(Check, AServoThatStopsMovingMidCheckIsTold) {
  sim::Scenario s = sim::scenario_by_name("paper", 2);
  s.truth.camera = s.truth.camera.resized(0.5);
  const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
  const PanTiltModel model = method_model(Method::pantilt, s, input).model;
  CheckOptions options;
  options.max_targets = 16;
  options.rest_looks = 2;
  for (const std::size_t dies_after : {std::size_t(12), std::size_t(1000)}) {
    capture::ScriptedLink link;
    // The sim camera's pan servo stays where its last move before `dies_after` left it.
    const std::unique_ptr<capture::Camera> camera = capture::make_sim_camera(
        s,
        [&] {
          std::pair<double, double> at = link.moves.back();
          if (link.moves.size() > dies_after) at.first = link.moves[dies_after - 1].first;
          return at;
        },
        "the scripted board");
    const CheckResult result = check_aim(link, *camera, model, render::dataset_rig(s), options);
    for (const std::string& w : result.warnings) std::printf("dies after move %zu: %s\n", dies_after, w.c_str());
    if (dies_after > link.moves.size()) {
      EXPECT_TRUE(result.warnings.empty());  // the same check with the servo alive
      continue;
    }
    ASSERT_GE(result.warnings.size(), 1u);
    bool named = false;
    for (const std::string& w : result.warnings) named = named || w.find("pan servo") != std::string::npos;
    EXPECT_TRUE(named) << "no warning names the pan servo";
  }
}

// rig.yaml's board of another size than the one in view: the check says which size it sees.
TEST(Check, ABoardOfAnotherSizeThanTheRigsIsNamed) {
  sim::Scenario s = sim::scenario_by_name("desk", 1);
  s.truth.camera = s.truth.camera.resized(0.5);
  io::DatasetRig rig = render::dataset_rig(s);
  const int cols = rig.board.cols, rows = rig.board.rows;
  rig.board.cols = cols - 1;
  capture::ScriptedLink link;
  const std::unique_ptr<capture::Camera> camera =
      capture::make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
  try {
    check_aim(link, *camera, s.truth, rig);
    ADD_FAILURE() << "a board of the wrong size was checked";
  } catch (const InputError& e) {
    const std::string told = e.what();
    EXPECT_NE(told.find("set board.cols: " + std::to_string(cols) + " and board.rows: " + std::to_string(rows)), std::string::npos)
        << told;
  }
}

}  // namespace
}  // namespace pantilt::eval
