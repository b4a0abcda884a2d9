// The targeting experiment over the servos' whole travel (pantilt::eval, --targets wide and
// full): board stations and bending servo maps against lines and the oracle. Labelled slow
// (about 10 s, seven stations' calibrations a seed): run in the dev pass only.
#include <gtest/gtest.h>

#include "pantilt/eval/targeting.hpp"

#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/sim/scenario.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::eval {
namespace {

/// The mean RMSE (mm) of `method` in the experiment's summary.
double rmse_mm_of(const Experiment& e, Method method) {
  for (const MethodSummary& s : e.summary) {
    if (s.method == method) return s.mean.rmse_mm;
  }
  ADD_FAILURE() << "no " << to_string(method);
  return 0.0;
}

// Points over the paper rig's working range (pan +-55 deg, tilt +-27 deg, 1.2 to 4.5 m), its
// servos bending by up to 1.8 deg: with five board stations about pan and two about tilt
// covering it, pantilt comes within 1.2x of the oracle (measured over 10 seeds,
// docs/benchmarks.md: 1.04x, sd of each RMSE 0.3-0.4 mm); straight maps miss by over 2x the
// oracle there, and one station's curve, extrapolated, lands between.
TEST(Targeting, OverTheWorkingRangeStationsAndCurvesComeWithinTheOraclesReach) {
  ExperimentOptions options;
  options.seeds = {1, 2, 3};
  options.methods = {Method::pantilt_line, Method::pantilt, Method::oracle};
  options.targets = TargetSet::full;
  options.stations = 5;
  options.tilt_stations = 2;
  const Experiment covered = run_experiment("paper", options);
  EXPECT_EQ(covered.targets, kRangeTargets);
  EXPECT_EQ(covered.stations, 7);
  const double oracle = rmse_mm_of(covered, Method::oracle);
  EXPECT_LT(rmse_mm_of(covered, Method::pantilt), 1.2 * oracle);
  EXPECT_GT(rmse_mm_of(covered, Method::pantilt_line), 1.8 * oracle);
  for (const MethodSummary& s : covered.summary) EXPECT_EQ(s.failed, 0) << to_string(s.method);
  options.stations = 1;
  options.tilt_stations = 0;
  options.methods = {Method::pantilt, Method::oracle};
  const Experiment one = run_experiment("paper", options);
  EXPECT_GT(rmse_mm_of(one, Method::pantilt), rmse_mm_of(covered, Method::pantilt));
  EXPECT_NE(format_markdown(covered).find("points over the working range; 7 board stations"), std::string::npos)
      << format_markdown(covered);
}

// On servos that do not bend, within the swept range, the maps the data chose (lines mostly;
// a curve where noise suggests one) aim as well as lines (10 seeds: 4.46 against 4.46 mm, sd
// 0.32): here within 5 % on three seeds.
TEST(Targeting, OnStraightServosCurvesAimAsWellAsLines) {
  ExperimentOptions options;
  options.seeds = {1, 2, 3};
  options.methods = {Method::pantilt_line, Method::pantilt};
  options.targets = TargetSet::wide;
  options.servo_shape = sim::ServoShape::straight;
  const Experiment e = run_experiment("paper", options);
  EXPECT_LT(rmse_mm_of(e, Method::pantilt), 1.05 * rmse_mm_of(e, Method::pantilt_line));
}

// Beyond the sweep (one board: the paper rig's sweep reaches about +-22 deg of pan, the targets
// +-55 deg): the map goes on with the slope the sweep determines against a typical servo's bow
// (with_fitted_beyond_slopes), which on bending servos aims no worse than a straight map, on
// S-shaped ones too (48 seeds x 3 presets, docs/aiming.md: paper 8.27 against 9.49 mm, S-shaped
// 22.2 against 23.2).
TEST(Targeting, BeyondTheSweepTheMapAimsNoWorseThanALine) {
  ExperimentOptions options;
  options.seeds = {1, 2, 3, 4};
  options.methods = {Method::pantilt_line, Method::pantilt};
  options.targets = TargetSet::full;
  for (const sim::ServoShape shape : {sim::ServoShape::preset, sim::ServoShape::s_shaped}) {
    options.servo_shape = shape;
    const Experiment e = run_experiment("paper", options);
    EXPECT_LT(rmse_mm_of(e, Method::pantilt), rmse_mm_of(e, Method::pantilt_line)) << sim::to_string(shape);
  }
}

// Every aim predicts its error (AimResult::predicted_error from calib::model_uncertainty): over
// seeds the observed RMS across the ray and in the image over the predicted RMS is within
// 0.7-1.3, inside the swept range and over the working range beyond it (docs/aiming.md: inside
// 0.97-1.17 over 6 seeds x 4 presets; beyond 0.79-1.16 over 48, where the sweep's own bends
// make each seed's prediction spread by 0.25-0.47: 12 seeds here, 0.91 on the paper rig).
TEST(Targeting, ThePredictedErrorMatchesTheObservedInsideAndBeyondTheSweep) {
  ExperimentOptions options;
  options.seeds = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  options.methods = {Method::pantilt};
  for (const TargetSet set : {TargetSet::wide, TargetSet::full}) {
    options.targets = set;
    const Experiment e = run_experiment("paper", options);
    const std::optional<PredictionCheck> check = prediction_check(e, Method::pantilt);
    ASSERT_TRUE(check.has_value());
    EXPECT_EQ(check->seeds, 12);
    EXPECT_GT(check->mm_mean, 0.7) << to_string(set);
    EXPECT_LT(check->mm_mean, 1.3) << to_string(set);
    EXPECT_GT(check->px_mean, 0.7) << to_string(set);
    EXPECT_LT(check->px_mean, 1.3) << to_string(set);
    EXPECT_NE(format_markdown(e).find("pantilt's predicted 1-sigma errors against the observed"), std::string::npos);
  }
}

// S-shaped servos (terms of degree 3 and 5 of opposite signs, 0.5-1.2 deg at 0.6 of the travel)
// bend beyond the sweep by 2-4x a hobby servo's prior bow, and a sweep of the centre sees their
// S only at 1-5 of its sigmas. Their predicted error counts the S-bend the sweep showed (its
// square less its variance, growing as the cube of the distance from rest): over 24 paper seeds
// observed over predicted 0.96 across the ray (2.38 with the prior alone; per seed 0.3-2.6).
TEST(Targeting, OnSShapedServosThePredictionBeyondTheSweepCountsTheSBendItShowed) {
  ExperimentOptions options;
  options.seeds.clear();
  for (unsigned seed = 1; seed <= 24; ++seed) options.seeds.push_back(seed);
  options.methods = {Method::pantilt};
  options.targets = TargetSet::full;
  options.servo_shape = sim::ServoShape::s_shaped;
  const Experiment e = run_experiment("paper", options);
  const std::optional<PredictionCheck> check = prediction_check(e, Method::pantilt);
  ASSERT_TRUE(check.has_value());
  EXPECT_EQ(check->seeds, 24);
  EXPECT_GT(check->mm_mean, 0.7);
  EXPECT_LT(check->mm_mean, 1.3);
  EXPECT_GT(check->px_mean, 0.7);
  EXPECT_LT(check->px_mean, 1.3);
}

// A curve found by chance: desk seed 23's straight pan servo, whose sweep (22 moves, 0.07 deg
// settling scatter) chose a curve of three terms bending 0.21 deg at 4.5 of its sigmas. Shrunk
// by the end slope's own size its beyond slopes kept 90 % of a slope 7 % off the gain, and the
// full-range aim missed by 9x the straight map's (16.9 against 1.9 mm); shrunk by a typical
// bow, whose end-slope change the sweep cannot tell from its noise there, 2.0x (what is left is
// the curve's own error at the range's end).
TEST(Targeting, ACurveFoundByChanceIsNotFollowedFarBeyondTheSweep) {
  ExperimentOptions options;
  options.seeds = {23};
  options.methods = {Method::pantilt_line, Method::pantilt};
  options.targets = TargetSet::full;
  options.servo_shape = sim::ServoShape::straight;
  const Experiment e = run_experiment("desk", options);
  const double line = rmse_mm_of(e, Method::pantilt_line), curve = rmse_mm_of(e, Method::pantilt);
  ASSERT_GT(curve, 1.2 * line) << "the seed's sweep no longer chooses a curve: the test needs another";
  EXPECT_LT(curve, 2.5 * line);
}

// A camera nobody calibrated (pt_sim --no-intrinsics: rig.yaml gives the image size alone) on
// the webcam rig (its strong lens) with 8 diagonal poses: pt_eval --dataset fits it with the rig
// as pt_calibrate does (the bundle fit of the images' corners, the camera refined), and the
// true rig's camera sees where each aim lands. Over 4 seeds of the targeting draws over the
// working range, pantilt comes within 1.5x of the oracle (measured 1.21x) and its predicted
// 1-sigma error, which carries the estimated camera's covariance, matches the observed error
// to 0.7-1.3 (measured 0.98 over 6 seeds; 0.96-1.59 on three random webcams, docs/aiming.md).
TEST(Targeting, WithACameraToEstimateThePredictedErrorMatchesTheObserved) {
  const pantilt::testing::TempDir dir;
  sim::Scenario s = sim::webcam_scenario(3);
  s.mixed_frames = 8;
  render::DatasetWriteOptions write;
  write.intrinsics = false;
  render::write_dataset(s, dir.path() / "d", write);
  ExperimentOptions options;
  options.seeds = {1, 2, 3, 4};
  options.methods = {Method::pantilt, Method::oracle};
  options.targets = TargetSet::full;
  const Experiment e = run_experiment_on_dataset(dir.path() / "d", options);
  EXPECT_LT(rmse_mm_of(e, Method::pantilt), 1.5 * rmse_mm_of(e, Method::oracle));
  const std::optional<PredictionCheck> check = prediction_check(e, Method::pantilt);
  ASSERT_TRUE(check);
  EXPECT_GT(check->mm_mean, 0.7);
  EXPECT_LT(check->mm_mean, 1.3);
  EXPECT_GT(check->px_mean, 0.7);
  EXPECT_LT(check->px_mean, 1.3);
}

}  // namespace
}  // namespace pantilt::eval
