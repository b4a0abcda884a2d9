// Calibration against the synthetic rig's truth: noise-free sweeps over many random rigs are
// recovered exactly; on the noisy paper preset the rigid fit's reported sigmas match its
// spread over seeds; outliers; each bad input refused with its message.
#include "pantilt/calib/calibrate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <regex>
#include <tuple>
#include <utility>

#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"
#include "calib/sweep_input.hpp"

namespace pantilt::calib {
namespace {

/// Axes to 1e-6 rad and 1 um, gains to 1e-6 (unless `gains` is false: the per-sweep methods'
/// lines): what noise-free input gives back.
void expect_recovered(const Result& r, const sim::Scenario& s, const std::string& where, bool gains = true) {
  EXPECT_LT(direction_error_deg(r.model.pan_axis, s.truth.pan_axis), rad_to_deg(1e-6)) << where;
  EXPECT_LT(direction_error_deg(r.model.tilt_axis, s.truth.tilt_axis), rad_to_deg(1e-6)) << where;
  EXPECT_LT(point_error_mm(r.model.pan_axis, s.truth.pan_axis), 1e-3) << where;
  EXPECT_LT(point_error_mm(r.model.tilt_axis, s.truth.tilt_axis), 1e-3) << where;
  if (!gains) return;
  EXPECT_NEAR(r.model.pan_servo.gain_rad_per_us() / s.truth.pan_servo.gain_rad_per_us(), 1.0, 1e-6) << where;
  EXPECT_NEAR(r.model.tilt_servo.gain_rad_per_us() / s.truth.tilt_servo.gain_rad_per_us(), 1.0, 1e-6) << where;
}

/// The input calibrated by `method`, with the other options' defaults.
Result calibrate_by(const Input& input, Method method) {
  Options options;
  options.method = method;
  return calibrate(input, options);
}

/// Which rig and method a failure is about.
std::string where_of(const sim::Scenario& s, Method method) {
  return s.name + " seed " + std::to_string(s.seed) + " " + to_string(method);
}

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

/// A second board station: the scenario's board turned about the true pan axis by
/// `station_deg`, seen by a pan sweep of `half_deg` either side of it (tilt at rest, 13
/// frames) and a tilt sweep of +-8 deg with pan there (7 frames), appended to `input` as
/// station 1 (noise-free corners and pixels).
void add_station(const sim::Scenario& s, double station_deg, double half_deg, Input& input) {
  sim::Scenario moved = s;
  const RotationAxis& pan = s.truth.pan_axis;
  Eigen::Isometry3d turn = Eigen::Isometry3d::Identity();
  turn.linear() = Eigen::AngleAxisd(deg_to_rad(station_deg), pan.direction()).toRotationMatrix();
  turn.translation() = pan.point() - turn.linear() * pan.point();
  moved.world_T_board = turn * s.world_T_board;
  std::vector<sim::FrameObservation> frames;
  const ServoMap& pan_map = s.truth.pan_servo;
  const ServoMap& tilt_map = s.truth.tilt_servo;
  const auto observe = [&](double pan_rad, double tilt_rad) {
    const double pan_us = pan_map.pulse_us(pan_rad);
    const double tilt_us = tilt_map.pulse_us(tilt_rad);
    frames.push_back(sim::observe_frame(moved, int(input.frames.size() + frames.size()), pan_us, tilt_us,
                                        {pan_map.angle_rad(pan_us), tilt_map.angle_rad(tilt_us)}, sim::kCornerStream));
  };
  for (int i = 0; i < 13; ++i) observe(deg_to_rad(station_deg - half_deg + 2 * half_deg * i / 12.0), 0.0);
  for (int i = 0; i < 7; ++i) observe(deg_to_rad(station_deg), deg_to_rad(-8.0 + 16.0 * i / 6.0));
  for (Frame f : input_from(moved, frames, /*noisy=*/false).frames) {
    f.station = 1;
    input.frames.push_back(f);
  }
}

/// The largest true pan angle of a sweep's frames, deg.
double widest_pan_deg(const std::vector<sim::FrameObservation>& sweep) {
  double widest = 0.0;
  for (const sim::FrameObservation& f : sweep) widest = std::max(widest, rad_to_deg(f.true_angles.pan_rad));
  return widest;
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

// A station whose pan pulses overlap no other station's cannot be tied to them: refused, naming
// it and the ranges; the methods that fit one placement refuse several.
TEST(Calibrate, AStationWithoutOverlapIsRefusedNamingIt) {
  const sim::Scenario s = without_servo_errors(sim::paper_scenario(1));
  const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
  Input input = input_from(s, sweep, /*noisy=*/false);
  add_station(s, widest_pan_deg(sweep) + 14.0, 10.0, input);
  try {
    calibrate(input);
    ADD_FAILURE() << "a station without overlap was calibrated";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("station 1 sees pan pulses [0-9.]+\\.\\.[0-9.]+ us, which overlap "
                                                       "no station joined to station 0 \\(station 0: [0-9.]+\\.\\.[0-9.]+ us\\)")))
        << e.what();
    EXPECT_NE(std::string(e.what()).find("let neighbouring stations share about 10 deg of travel"), std::string::npos);
  }
  Input overlapping = input_from(s, sweep, /*noisy=*/false);
  add_station(s, widest_pan_deg(sweep) + 6.0, 10.0, overlapping);
  Options linear;
  linear.method = Method::linear;
  EXPECT_THROW(calibrate(overlapping, linear), InputError);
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

// On the paper rig's noisy sweep (0.1 px corners), the bundle fit with the camera held is
// within its own sigmas' reach of the truth, as the rigid fit is.
TEST(Calibrate, BundleOnNoisyPixelsIsWithinItsSigmas) {
  const sim::Scenario s = sim::paper_scenario(11);
  const Input input = input_from(s, sim::observe_sweep(s));
  Options options;
  options.method = Method::bundle;
  const Result r = calibrate(input, options);
  EXPECT_EQ(r.method, Method::bundle);
  EXPECT_FALSE(r.camera);
  // 0.1 px of detection noise on each coordinate: the RMS of the residuals' lengths is
  // sqrt(2) 0.1 px, less the little the fit's ~60 parameters take of 5,460 residuals.
  EXPECT_NEAR(r.rms_residual_px, std::sqrt(2.0) * 0.1, 0.01);
  for (const auto& [estimated, truth, sigma] : {std::tuple{&r.model.pan_axis, &s.truth.pan_axis, &r.pan},
                                               std::tuple{&r.model.tilt_axis, &s.truth.tilt_axis, &r.tilt}}) {
    EXPECT_LT(direction_error_deg(*estimated, *truth), 4 * sigma->direction_deg);
    EXPECT_LT(point_error_mm(*estimated, *truth), 4 * sigma->point_mm);
  }
}

TEST(Calibrate, BundleRefusesCornersWithoutPixels) {
  const sim::Scenario s = sim::paper_scenario(3);
  Input input = input_from(s, sim::observe_sweep(s));
  input.frames[4].corners[7].pixel = Eigen::Vector2d::Constant(std::nan(""));
  Options options;
  options.method = Method::bundle;
  try {
    calibrate(input, options);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 4: corner"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("has no pixel"), std::string::npos) << e.what();
  }
}

// Frames where the board is not found are left out of the input, but the servo moves made at
// them still decide where the next frames arrived from. The first pose of a sweep is reached
// from above (a take-up) and, at the edge of the range, is the frame most likely to lose the
// board; without its move, the next pose would count as arriving from above too.
TEST(Calibrate, AMoveAtALeftOutFrameStillSetsTheApproachForTheBacklash) {
  sim::Scenario s = sim::paper_scenario(7);
  s.pan_behaviour = s.tilt_behaviour = {/*backlash_us=*/3.0, 0.0, 0.0};  // so the sweep fits exactly
  const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
  io::Dataset dataset;
  dataset.rig.board = s.board;
  dataset.rig.pan_servo = ServoMap(s.pan_nominal.rest_us(), s.pan_nominal.gain_rad_per_us(), kHobbyMin_us, kHobbyMax_us);
  dataset.rig.tilt_servo = ServoMap(s.tilt_nominal.rest_us(), s.tilt_nominal.gain_rad_per_us(), kHobbyMin_us, kHobbyMax_us);
  dataset.rig.camera = s.truth.camera;
  // Frame 1 is pan's first pose, the take-up from above; frame 2 arrives from below, from it.
  ASSERT_NE(sweep[1].pan_us, s.pan_nominal.rest_us());
  ASSERT_LT(sweep[1].pan_us, sweep[2].pan_us);
  ASSERT_LT(sweep[2].pan_us, s.pan_nominal.rest_us());
  std::vector<io::DatasetCorner> corners;
  for (const sim::FrameObservation& f : sweep) {
    dataset.frames.push_back({f.frame, f.pan_us, f.tilt_us, "", ""});
    if (f.frame == sweep[1].frame) continue;  // the board was not found
    for (const sim::CornerObservation& c : f.corners) corners.push_back({f.frame, c.row, c.col, c.true_camera_m});
  }
  Input input = pipeline::input_from_dataset(dataset, corners, input_from(s, sweep).noise);
  ASSERT_EQ(input.frames.size(), sweep.size() - 1);
  ASSERT_EQ(input.frames[1].frame, sweep[2].frame);
  EXPECT_EQ(input.frames[1].pan_from_us, sweep[1].pan_us);
  for (const Frame& f : input.frames) {
    EXPECT_EQ(f.tilt_from_us, std::nullopt) << "frame " << f.frame;
    if (f.frame != sweep[2].frame) {
      EXPECT_EQ(f.pan_from_us, std::nullopt) << "frame " << f.frame;
    }
  }

  Options options;
  options.method = Method::refined;
  const Result kept = calibrate(input, options);
  EXPECT_NEAR(kept.model.pan_servo.backlash_us(), 3.0, 1e-3);
  EXPECT_NEAR(kept.model.pan_servo.gain_rad_per_us() / s.truth.pan_servo.gain_rad_per_us(), 1.0, 1e-6);
  // As it was before the input kept the move: frame 2 taken as arriving from above, from rest.
  // Measured: backlash 2.85 us and the gain 0.11 % high (twice its sigma on this preset).
  input.frames[1].pan_from_us.reset();
  const Result lost = calibrate(input, options);
  EXPECT_GT(std::abs(lost.model.pan_servo.backlash_us() - 3.0), 0.05);
  EXPECT_GT(std::abs(lost.model.pan_servo.gain_rad_per_us() / s.truth.pan_servo.gain_rad_per_us() - 1.0), 1e-4);
}

// Away and back at a left-out frame: the pulse is the same as the frame before, but the servo
// moved, and it arrived from above.
TEST(Calibrate, AServoThatWentAwayAndBackAtALeftOutFrameArrivesFromThere) {
  io::Dataset dataset;
  dataset.rig.pan_servo = dataset.rig.tilt_servo = ServoMap(1500.0, 0.0016, kHobbyMin_us, kHobbyMax_us);
  for (const auto& [frame, pan_us] : {std::pair{0, 1500.0}, {1, 1600.0}, {2, 1700.0}, {3, 1600.0}}) {
    dataset.frames.push_back({frame, pan_us, 1500.0, "", ""});
  }
  std::vector<io::DatasetCorner> corners;
  for (const int frame : {0, 1, 3}) corners.push_back({frame, 0, 0, Eigen::Vector3d(0, 0, 1)});
  const Input input = pipeline::input_from_dataset(dataset, corners, NoiseModel{});
  ASSERT_EQ(input.frames.size(), 3u);
  EXPECT_EQ(input.frames[0].pan_from_us, std::nullopt);
  EXPECT_EQ(input.frames[1].pan_from_us, std::nullopt);
  EXPECT_EQ(input.frames[2].pan_from_us, 1700.0);
  for (const Frame& f : input.frames) EXPECT_EQ(f.tilt_from_us, std::nullopt);
}

/// The message calibrate() gives for an input, or "(no error)".
std::string error_of(const Input& input) {
  try {
    calibrate(input);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

class CalibrateBadInput : public ::testing::Test {
 protected:
  sim::Scenario scenario_ = sim::paper_scenario(5);
  Input input_ = input_from(scenario_, sim::observe_sweep(scenario_));
  Frame& frame(int k) { return input_.frames[std::size_t(k)]; }
  void expect(const std::string& pattern) {
    const std::string message = error_of(input_);
    EXPECT_TRUE(std::regex_search(message, std::regex(pattern))) << message;
  }
};

TEST_F(CalibrateBadInput, TheUntouchedInputCalibrates) { EXPECT_EQ(error_of(input_), "(no error)"); }

TEST_F(CalibrateBadInput, TooFewFramesInASweep) {
  input_.frames.erase(input_.frames.begin() + 29, input_.frames.begin() + 35);  // 4 tilt frames left
  expect("the tilt sweep has 4 frames; at least 5 are needed");
}

TEST_F(CalibrateBadInput, SweepUnderTenDegrees) {
  for (int k = 1; k <= 28; ++k) frame(k).pan_us = 1500 + (k - 14) * 2.0 + (k == 14 ? 0.5 : 0.0);
  expect("the pan sweep covers [0-9.]+ deg \\(nominal\\); at least 10 deg");
}

TEST_F(CalibrateBadInput, NonFiniteCorner) {
  frame(7).corners[3].camera_m.x() = NAN;
  expect("frame 7: corner \\(0, 3\\) is not finite");
}

TEST_F(CalibrateBadInput, CovariancesThatAreNotOnes) {
  frame(6).corners[2].covariance_m2 = -Eigen::Matrix3d::Identity();
  expect("frame 6: corner \\(0, 2\\)'s covariance is not positive definite");
  frame(6).corners[2].covariance_m2.setZero();
  frame(8).corners[4].pixel_covariance_px2 << 1, 2, 2, 1;
  expect("frame 8: corner \\(0, 4\\)'s pixel covariance is not positive definite");
}

TEST_F(CalibrateBadInput, CornersMissing) {
  frame(9).corners.resize(20);
  expect("frame 9: 20 of 70 corners; at least half are needed");
}

TEST_F(CalibrateBadInput, RestFrameMissingCorners) {
  frame(0).corners.pop_back();
  expect("frame 0 \\(the rest frame\\): 69 of 70 corners");
}

TEST_F(CalibrateBadInput, NoRestFrame) {
  frame(0).pan_us = 1501;
  expect("no frame has both rest pulses");
}

TEST_F(CalibrateBadInput, CornerOrderFlipped) {
  for (CornerMeasurement& c : frame(12).corners) {
    c.row = scenario_.board.rows - 1 - c.row;
    c.col = scenario_.board.cols - 1 - c.col;
  }
  expect("frame 12: the corner order is flipped against the rest frame");
}

TEST_F(CalibrateBadInput, PointsThatAreNotTheBoard) {
  for (CornerMeasurement& c : frame(15).corners) c.camera_m *= 1.5;  // a board 1.5 times too big
  expect("frame 15: neighbouring corners are [0-9.]+ mm apart \\(median\\), but the board's squares are 100 mm");
}

TEST_F(CalibrateBadInput, UnknownMethodName) {
  EXPECT_THROW(method_from_string("magic"), InputError);
  EXPECT_EQ(method_from_string("joint"), Method::joint);
}

}  // namespace
}  // namespace pantilt::calib
