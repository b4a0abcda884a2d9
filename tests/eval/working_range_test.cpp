// The targeting experiment over the servos' whole travel (pantilt::eval, --targets wide and
// full): board stations and bending servo maps against lines and the oracle. Labelled slow
// (about 10 s, seven stations' calibrations a seed): run in the dev pass only.
#include <gtest/gtest.h>

#include "pantilt/eval/targeting.hpp"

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
  options.straight_servos = true;
  const Experiment e = run_experiment("paper", options);
  EXPECT_LT(rmse_mm_of(e, Method::pantilt), 1.05 * rmse_mm_of(e, Method::pantilt_line));
}

}  // namespace
}  // namespace pantilt::eval
