// The targeting experiment (pantilt::eval): its figures of merit, the measurement of where a
// target lands against known truth, and the accuracy targets of the paper's experiment.
#include "pantilt/eval/targeting.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/core.hpp>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/eval/chart.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/render/truth.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::eval {
namespace {

TEST(Targeting, MetricsAreThePapersRmseAndMae) {
  std::vector<TargetOutcome> outcomes(3);
  outcomes[0] = {0, AimStatus::ok, 1500, 1500, Eigen::Vector2d(3, 4), Eigen::Vector3d(1e-3, -2e-3, 2e-3), PointingError{2.0, 1.0}, 3.0};
  outcomes[1] = {1, AimStatus::ok, 1500, 1500, Eigen::Vector2d(0, -1), Eigen::Vector3d(0, 0, -1e-3), PointingError{1.0, 2.0}, 1.0};
  outcomes[2] = {2, AimStatus::out_of_limits, 0, 0, Eigen::Vector2d(100, 100), Eigen::Vector3d(1, 1, 1), std::nullopt, 0.0};
  const Metrics m = metrics_of(outcomes);
  EXPECT_EQ(m.targets, 2);
  EXPECT_EQ(m.failed, 1);
  EXPECT_NEAR(m.rmse_px, std::sqrt((25.0 + 1.0) / 2), 1e-12);
  EXPECT_NEAR(m.mae_x_px, 1.5, 1e-12);
  EXPECT_NEAR(m.mae_y_px, 2.5, 1e-12);
  EXPECT_NEAR(m.rmse_mm, std::sqrt((9.0 + 1.0) / 2), 1e-9);
  EXPECT_NEAR(m.mae_x_mm, 0.5, 1e-9);
  EXPECT_NEAR(m.mae_y_mm, 1.0, 1e-9);
  EXPECT_NEAR(m.mae_z_mm, 1.5, 1e-9);
  // The predictions' and the errors across the ray's RMS over the aimed targets.
  EXPECT_NEAR(m.across_rmse_mm, std::sqrt((9.0 + 1.0) / 2), 1e-12);
  EXPECT_NEAR(m.predicted_mm, std::sqrt((4.0 + 1.0) / 2), 1e-12);
  EXPECT_NEAR(m.predicted_px, std::sqrt((1.0 + 4.0) / 2), 1e-12);
}

/// A scenario whose servos and sensor are perfect, so that only the firmware's 0.5 us step
/// stands between the true model's aim and the target.
sim::Scenario perfect(sim::Scenario s) {
  s.pan_behaviour = {};
  s.tilt_behaviour = {};
  s.sensor.pixel_sigma_px = 0.0;
  s.sensor.depth_noise = false;
  return s;
}

// Property over random rigs: the true model on a perfect rig lands every target on the
// requested pixel within what the pulse step allows (each joint off by at most 0.25 us), and
// the measured 3D point on the predicted one within the step's lever arm; the ideal model does
// not (its error is the rig's skew and offsets).
TEST(Targeting, OracleOnAPerfectRigLandsWithinThePulseStep) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const sim::Scenario s = perfect(sim::random_scenario(seed));
    const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
    const std::vector<Eigen::Vector3d> targets = rest_targets(input);
    const double step_rad = std::max(s.truth.pan_servo.gain_rad_per_us(), s.truth.tilt_servo.gain_rad_per_us()) *
                            kPulseStep_us / 2;
    const std::optional<Eigen::Vector2d> pixel =
        seed % 2 == 0 ? std::optional<Eigen::Vector2d>(Eigen::Vector2d(s.truth.camera.width * 0.4, s.truth.camera.height * 0.6))
                      : std::nullopt;
    const MethodModel oracle = method_model(Method::oracle, s, input);
    TargetingOptions options;
    options.pixel = pixel;
    const std::vector<TargetOutcome> outcomes = run_targeting(s, oracle.model, targets, options);
    const double reach_m = 1.5 * (targets.front().norm() + s.truth.pan_axis.point().norm() + s.truth.tilt_axis.point().norm());
    for (const TargetOutcome& o : outcomes) {
      ASSERT_EQ(o.status, AimStatus::ok) << "seed " << seed << " target " << o.target;
      // Up to ~1.4 fx px per radian of angle error near the image centre, for both joints.
      EXPECT_LT(o.pixel_error_px.norm(), 2 * 1.5 * s.truth.camera.fx * step_rad) << "seed " << seed;
      EXPECT_LT(o.error_m.norm(), 2 * reach_m * step_rad) << "seed " << seed;
    }
    const MethodModel ideal = method_model(Method::ideal, s, input);
    options.solver = ideal.solver;
    const Metrics ideal_metrics = metrics_of(run_targeting(s, ideal.model, targets, options));
    EXPECT_GT(ideal_metrics.rmse_px, 5 * metrics_of(outcomes).rmse_px) << "seed " << seed;
  }
}

// A servo's backlash without the take-up strategy: the true rig moved from above lands half
// the backlash short, so an oracle that ignored it would miss; with it, it lands.
TEST(Targeting, ArrivingFromBelowRemovesTheBacklash) {
  sim::Scenario s = perfect(sim::paper_scenario(3));
  s.pan_behaviour.backlash_us = 6.0;
  s.tilt_behaviour.backlash_us = 6.0;
  const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
  const std::vector<Eigen::Vector3d> targets = rest_targets(input);
  const PanTiltModel with = sim::true_calibration(s);
  PanTiltModel without = with;
  without.pan_servo = ServoMap(with.pan_servo.rest_us(), with.pan_servo.gain_rad_per_us(), with.pan_servo.min_us(),
                                with.pan_servo.max_us());
  without.tilt_servo = ServoMap(with.tilt_servo.rest_us(), with.tilt_servo.gain_rad_per_us(),
                                 with.tilt_servo.min_us(), with.tilt_servo.max_us());
  const Metrics m_with = metrics_of(run_targeting(s, with, targets));
  const Metrics m_without = metrics_of(run_targeting(s, without, targets));
  // Half of 6 us at 0.09 deg/us is 4.7 mrad: ~5 px per joint on the Kinect's 1081 px focal length.
  EXPECT_GT(m_without.rmse_px, 3.0);
  EXPECT_LT(m_with.rmse_px, 0.6);
}

// The paper's experiment on its own rig, 5 seeds: the accuracy targets of the issue. The
// measured ratios (docs/benchmarks.md) are 7x, 3.4x and 1.01x; the margins are wide against
// the spread over seeds (sd of the RMSE 0.2-0.3 mm).
TEST(Targeting, PaperPresetMeetsTheTargets) {
  const Experiment e = run_experiment("paper");
  ASSERT_EQ(e.summary.size(), 4u);
  const auto rmse_mm = [&](Method m) {
    for (const MethodSummary& s : e.summary) {
      if (s.method == m) {
        EXPECT_EQ(s.failed, 0) << to_string(m);
        return s.mean.rmse_mm;
      }
    }
    ADD_FAILURE() << "no " << to_string(m);
    return 0.0;
  };
  const double pantilt = rmse_mm(Method::pantilt);
  EXPECT_LT(3.0 * pantilt, rmse_mm(Method::ideal));
  EXPECT_LT(1.5 * pantilt, rmse_mm(Method::paper));
  EXPECT_LT(pantilt, 1.2 * rmse_mm(Method::oracle));
  EXPECT_EQ(e.runs.size(), 20u);
  // The outputs carry every run and every method.
  std::istringstream csv(format_csv(e));
  int lines = 0;
  for (std::string line; std::getline(csv, line);) ++lines;
  EXPECT_EQ(lines, 21);
  EXPECT_NE(format_markdown(e).find("| pantilt |"), std::string::npos);
  const cv::Mat chart = draw_targeting_chart(e);
  EXPECT_EQ(chart.type(), CV_8UC3);
  EXPECT_GT(chart.cols, 1000);
}

// Point targets on a perfect rig: the oracle lands each within the pulse step, over random
// rigs and both range sets.
TEST(Targeting, PointTargetsLandWithinThePulseStepForTheOracle) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const sim::Scenario s = perfect(sim::random_scenario(seed));
    const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
    const double step_rad = std::max(s.truth.pan_servo.slope_rad_per_us(s.truth.pan_servo.min_us()),
                                     s.truth.pan_servo.slope_rad_per_us(s.truth.pan_servo.max_us())) *
                            kPulseStep_us;
    for (const TargetSet set : {TargetSet::wide, TargetSet::full}) {
      const std::vector<Eigen::Vector3d> targets = targets_of(set, s, input);
      ASSERT_EQ(int(targets.size()), kRangeTargets);
      TargetingOptions options;
      options.board_corners = false;
      const std::vector<TargetOutcome> outcomes = run_targeting(s, sim::true_calibration(s), targets, options);
      for (const TargetOutcome& o : outcomes) {
        ASSERT_EQ(o.status, AimStatus::ok) << "seed " << seed << " " << to_string(set) << " target " << o.target;
        EXPECT_LT(o.pixel_error_px.norm(), 2 * 1.5 * s.truth.camera.fx * step_rad) << "seed " << seed;
        EXPECT_LT(o.error_m.norm(), 2 * targets[std::size_t(o.target)].norm() * step_rad + 1e-9) << "seed " << seed;
      }
    }
  }
}

TEST(Targeting, DeskPresetRgbOnlyBeatsTheBaselines) {
  ExperimentOptions options;
  options.seeds = {1, 2, 3};
  const Experiment e = run_experiment("desk", options);
  EXPECT_FALSE(e.has_depth);
  const double ideal = e.summary[0].mean.rmse_mm;
  const double paper = e.summary[1].mean.rmse_mm;
  const double pantilt = e.summary[2].mean.rmse_mm;
  const double oracle = e.summary[3].mean.rmse_mm;
  EXPECT_LT(2.0 * pantilt, std::min(ideal, paper));
  EXPECT_LT(pantilt, 1.2 * oracle);
}

// A dataset carries its rig in truth.yaml: read back, it is the scenario that made it (here
// with servos unlike the preset's), so the oracle's targeting on the dataset is the same run
// as on the scenario itself; every method calibrates from the dataset.
TEST(Targeting, OnADatasetTheRigComesBackFromTruthYaml) {
  sim::Scenario s = sim::paper_scenario(4);
  s.pan_behaviour = {5.0, 0.5, 0.1};
  s.sensor.pixel_sigma_px = 0.2;
  const pantilt::testing::TempDir dir;
  render::DatasetWriteOptions write;
  write.images = false;
  render::write_dataset(s, dir.path() / "d", write);
  const sim::Scenario read = render::read_truth(dir.path() / "d");
  EXPECT_EQ(read.pan_behaviour.backlash_us, 5.0);
  EXPECT_EQ(read.pan_behaviour.deadband_us, 0.5);
  EXPECT_EQ(read.sensor.pixel_sigma_px, 0.2);
  EXPECT_EQ(read.truth.pan_servo.backlash_us(), 5.0);
  EXPECT_TRUE(read.world_T_board.isApprox(s.world_T_board, 1e-15));

  ExperimentOptions options;
  options.seeds = {4};
  const Experiment on_dataset = run_experiment_on_dataset(dir.path() / "d", options);
  ASSERT_EQ(on_dataset.summary.size(), 4u);
  const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
  const MethodModel oracle = method_model(Method::oracle, s, input);
  const Metrics direct = metrics_of(run_targeting(s, oracle.model, rest_targets(input)));
  // (to the decimals of corners.csv, which holds the targets)
  EXPECT_NEAR(on_dataset.summary[3].mean.rmse_px, direct.rmse_px, 1e-9);
  EXPECT_NEAR(on_dataset.summary[3].mean.rmse_mm, direct.rmse_mm, 1e-9);
  EXPECT_LT(2.0 * on_dataset.summary[2].mean.rmse_mm, on_dataset.summary[1].mean.rmse_mm);  // pantilt vs paper
  EXPECT_THROW(run_experiment_on_dataset(dir.path() / "nothing"), InputError);
}

// A dataset whose rig.yaml gives no intrinsics (pt_sim --no-intrinsics) can be evaluated only
// as pt_calibrate calibrates it, the camera fitted to the images' pixels with the rig: the
// board's corners as targets (measured through the camera), the methods that need the camera
// first (ideal, paper) and a dataset without images (corners.csv: 3D corners only) are refused
// before any fit, each naming rig.yaml's camera. (With images, working_range_test measures it.)
TEST(Targeting, ADatasetWithoutIntrinsicsIsRefusedWhereItNeedsTheCamera) {
  const sim::Scenario s = sim::paper_scenario(5);  // corners.csv from depth: no images to render
  const pantilt::testing::TempDir dir;
  render::DatasetWriteOptions write;
  write.intrinsics = false;
  write.images = false;
  render::write_dataset(s, dir.path() / "d", write);
  const auto refusal = [&](TargetSet targets, std::vector<Method> methods) {
    ExperimentOptions options;
    options.seeds = {1};
    options.targets = targets;
    options.methods = std::move(methods);
    try {
      run_experiment_on_dataset(dir.path() / "d", options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("evaluated");
  };
  const std::string board = refusal(TargetSet::board, {Method::oracle});
  EXPECT_NE(board.find("rig.yaml: camera: gives the image size only"), std::string::npos) << board;
  EXPECT_NE(board.find("use --targets wide or full"), std::string::npos) << board;
  const std::string paper = refusal(TargetSet::full, {Method::paper, Method::oracle});
  EXPECT_NE(paper.find("method paper needs the camera's intrinsics"), std::string::npos) << paper;
  const std::string corners = refusal(TargetSet::full, {Method::pantilt, Method::oracle});
  EXPECT_NE(corners.find("has no images"), std::string::npos) << corners;
}

// The sensor's depth noise law comes back from truth.yaml too (pt_sim --depth-noise); a law
// the file format does not know is refused, naming the key.
TEST(Targeting, TruthYamlKeepsTheDepthNoiseLaw) {
  const pantilt::testing::TempDir dir;
  for (const sim::DepthNoise law :
       {sim::DepthNoise::kinect_v2, sim::DepthNoise::constant, sim::DepthNoise::quadratic, sim::DepthNoise::isotropic}) {
    sim::Scenario s = sim::paper_scenario(5);
    s.sensor.depth_noise_law = law;
    render::DatasetWriteOptions write;
    write.images = false;
    const std::filesystem::path out = dir.path() / sim::to_string(law);
    render::write_dataset(s, out, write);
    EXPECT_EQ(render::read_truth(out).sensor.depth_noise_law, law) << sim::to_string(law);
  }
  const std::filesystem::path truth = dir.path() / "quadratic" / "truth.yaml";
  std::string text = pantilt::testing::slurp(truth);
  const std::string key = "depth_noise_law: quadratic";
  ASSERT_NE(text.find(key), std::string::npos) << text;
  text.replace(text.find(key), key.size(), "depth_noise_law: cubic");
  std::ofstream(truth) << text;
  try {
    render::read_truth(dir.path() / "quadratic");
    ADD_FAILURE() << "a bad law was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truth.sensor.depth_noise_law"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("must be kinect, constant, quadratic or isotropic"), std::string::npos) << e.what();
  }
}

TEST(Targeting, BadMethodPresetOrSeedsAreErrors) {
  EXPECT_THROW(method_from_string("spcm"), InputError);
  EXPECT_THROW(run_experiment("attic"), InputError);
  ExperimentOptions none;
  none.seeds.clear();
  EXPECT_THROW(run_experiment("paper", none), InputError);
}

}  // namespace
}  // namespace pantilt::eval
