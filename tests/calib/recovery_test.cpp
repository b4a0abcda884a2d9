// Noise-free recovery over many rigs, every method: sweeps of random rigs, several board
// stations, placements, bending servos, and the bundle fit's intrinsics from pixels. Each
// solves many problems, so these run in the dev pass only (label slow; under the sanitizers
// they took three minutes and exercise no code the other calibration tests do not).
#include <gtest/gtest.h>

#include <cmath>
#include <tuple>

#include "calib/recovery.hpp"
#include "calib/sweep_input.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::calib {
namespace {

// Straight servos: the linear and joint methods fit lines, and a random rig's tilt sweep of 8
// to 14 moves carries too few for its curve's three terms (bending servos: below).
TEST(Calibrate, NoiseFreeSweepsOfRandomRigsAreRecoveredExactly) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const sim::Scenario s = sim::with_straight_servos(without_servo_errors(sim::random_scenario(seed)));
    const Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    for (const Method method : {Method::linear, Method::joint, Method::rigid, Method::refined}) {
      expect_recovered(calibrate_by(input, method), s, where_of(s, method), method == Method::rigid || method == Method::refined);
    }
  }
}

// Two board stations: the rest frame's board and one turned past the end of its pan sweep,
// whose pan pulses overlap the first's by 4 deg. The second station's board pose is unknown and
// its pan angles are known only up to the offset the map fit finds where the pulses overlap:
// axes and maps come back to the truth from noise-free corners by every method that takes
// stations, on the presets and random rigs.
TEST(Calibrate, SeveralBoardStationsAreRecoveredExactlyFromNoiseFreeCorners) {
  for (const sim::Scenario& rig : {sim::paper_scenario(1), sim::desk_scenario(2), sim::random_scenario(3),
                                   sim::random_scenario(4), sim::random_scenario(5)}) {
    const sim::Scenario s = without_servo_errors(rig);
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    Input input = input_from(s, sweep, /*noisy=*/false);
    const double widest = widest_pan_deg(sweep);
    add_station(s, widest + 6.0, 10.0, input);
    for (const Method method : {Method::rigid, Method::refined, Method::bundle}) {
      const Result r = calibrate_by(input, method);
      const std::string where = where_of(s, method);
      expect_recovered(r, s, where);
      EXPECT_EQ(r.frames_used, int(input.frames.size())) << where;
      // Every pan move, both stations', on the one straight map once the offset is added back.
      bool second_station = false;
      for (const ServoSample& sample : r.servo_samples[0]) {
        EXPECT_NEAR(sample.residual_rad, 0.0, 1e-8) << where << " pulse " << sample.pulse_us;
        EXPECT_NEAR(sample.angle_rad, s.truth.pan_servo.angle_rad(sample.pulse_us), 1e-8) << where;
        second_station = second_station || sample.station == 1;
      }
      EXPECT_TRUE(second_station) << where;
    }
  }
}

// Board placements nearer and turned (pt_sim --placements), beside station 0 and a pan
// station, each swept about rest without a rest frame of its own: noise-free corners give the
// rig back exactly by every method that takes stations; the bundle fit refines the camera
// to the truth with them.
TEST(Calibrate, BoardPlacementsAreRecoveredExactlyFromNoiseFreeCorners) {
  for (sim::Scenario s : {sim::webcam_scenario(1), sim::random_scenario(6)}) {
    s = sim::with_straight_servos(without_servo_errors(s));
    s.stations = 2;
    s.placements = {{0.6, 0.0}, {1.0, 40.0}};
    const Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    for (const Method method : {Method::rigid, Method::refined, Method::bundle}) {
      expect_recovered(calibrate_by(input, method), s, where_of(s, method));
    }
    Options options;
    options.method = Method::bundle;
    options.intrinsics = Intrinsics::refine;
    const Result r = calibrate(input, options);
    expect_recovered(r, s, where_of(s, Method::bundle) + " camera refined");
    EXPECT_NEAR(r.model.camera.fx, s.truth.camera.fx, 1e-6) << s.name;
    EXPECT_NEAR(r.model.camera.cy, s.truth.camera.cy, 1e-6) << s.name;
  }
}

// Bending servos (the presets' bow and ripple, up to ~2 deg at the travel's ends) swept over
// three board stations about pan (and, on the paper rig, two more about tilt), with tilt
// sweeps long enough to carry their curves' terms: the maps come back to the truth over every
// pulse the sweep saw, their curves included, and the axes with them, from noise-free corners
// by every method that fits curves.
TEST(Calibrate, BendingServoMapsAreRecoveredExactlyFromNoiseFreeStations) {
  for (sim::Scenario s : {sim::paper_scenario(1), sim::desk_scenario(2), sim::random_scenario(3), sim::random_scenario(4)}) {
    s = without_servo_errors(s);
    s.stations = 3;
    s.tilt_stations = s.name == "paper" ? 2 : 0;
    s.tilt_frames = 24;
    const Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    for (const Method method : {Method::rigid, Method::refined, Method::bundle}) {
      const Result r = calibrate_by(input, method);
      const std::string where = where_of(s, method);
      expect_recovered(r, s, where);
      for (const auto& [fitted, truth, uncertainty] : {std::tuple{&r.model.pan_servo, &s.truth.pan_servo, &r.pan},
                                                       std::tuple{&r.model.tilt_servo, &s.truth.tilt_servo, &r.tilt}}) {
        EXPECT_FALSE(fitted->curve().empty()) << where;
        for (double pulse = fitted->calibrated_low_us(); pulse <= fitted->calibrated_high_us(); pulse += 5.0) {
          ASSERT_NEAR(fitted->angle_rad(pulse), truth->angle_rad(pulse), 1e-6) << where << " at " << pulse << " us";
        }
        // The bend reported is the true map's over the same pulses.
        const ServoMap true_over_range =
            truth->with_calibrated_range(fitted->calibrated_low_us(), fitted->calibrated_high_us());
        EXPECT_NEAR(fitted->bend_extreme().second, true_over_range.bend_extreme().second, 1e-6) << where;
        EXPECT_NEAR(uncertainty->bend_deg, rad_to_deg(true_over_range.bend_extreme().second), 1e-4) << where;
        EXPECT_GT(uncertainty->bend_sigma_deg, 0.0) << where;
      }
    }
  }
}

// The bundle fit on noise-free pixels of random rigs, its camera started off the truth (fx 2 %
// long, the principal point 6 px off, k1 0.02 off) and refined with the rest: the axes, the
// servo maps and the intrinsics come back to the truth (straight servos, as above).
TEST(Calibrate, BundleRecoversAxesMapsAndIntrinsicsFromNoiseFreePixels) {
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const sim::Scenario s = sim::with_straight_servos(without_servo_errors(sim::random_scenario(seed)));
    Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    input.rig.camera.fx *= 1.02;
    input.rig.camera.cx += 6.0;
    input.rig.camera.distortion[0] += 0.02;
    Options options;
    options.method = Method::bundle;
    options.intrinsics = Intrinsics::refine;
    const Result r = calibrate(input, options);
    const std::string where = "seed " + std::to_string(seed);
    expect_recovered(r, s, where);
    const PinholeCamera& c = r.model.camera;
    const PinholeCamera& t = s.truth.camera;
    EXPECT_NEAR(c.fx / t.fx, 1.0, 1e-6) << where;
    EXPECT_NEAR(c.fy / t.fy, 1.0, 1e-6) << where;
    EXPECT_NEAR(c.cx, t.cx, 1e-4) << where;
    EXPECT_NEAR(c.cy, t.cy, 1e-4) << where;
    for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(c.distortion[i], t.distortion[i], 1e-6) << where << " k" << i;
    EXPECT_LT(r.rms_residual_px, 1e-6) << where;
    ASSERT_TRUE(r.camera) << where;
  }
}

}  // namespace
}  // namespace pantilt::calib
