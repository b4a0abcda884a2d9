// Calibration against the synthetic rig's truth: a station that cannot be tied is refused; the
// bundle fit on noisy pixels stays within its sigmas; the backlash's approach across left-out
// frames; each bad input refused with its message (3D corners turned over against their
// pixels blamed on the 3D, not the numbering). (Noise-free recovery over many rigs:
// recovery_test.cpp.)
#include "pantilt/calib/calibrate.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <regex>
#include <tuple>
#include <utility>

#include "pantilt/core/error.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"
#include "calib/recovery.hpp"
#include "calib/sweep_input.hpp"

namespace pantilt::calib {
namespace {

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

// Options::cancelled is asked at every solver iteration; once it says so the calibration stops
// with Cancelled, within the iteration (Python's Ctrl-C during the fit, issue 29).
TEST(Calibrate, ACancelCheckStopsTheFitWithinAnIteration) {
  const sim::Scenario s = sim::paper_scenario(12);
  const Input input = input_from(s, sim::observe_sweep(s));
  for (const Method method : {Method::rigid, Method::bundle}) {
    Options options;
    options.method = method;
    int asked = 0;
    options.cancelled = [&asked] { return ++asked >= 3; };
    EXPECT_THROW(calibrate(input, options), Cancelled);
    EXPECT_LT(asked, 10);  // a parallel refit may ask once more before it stops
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

// A pulse mistyped in frames.csv (within the servo's range, so no reader can tell): the fit
// finds its move far off the map the other moves give, leaves it out of the map, names the
// frame, and the gain stays within its sigmas of the truth. Before, one such pulse (1300 us
// for 1500) moved the pan gain by -89 %. The clean inputs of the same rigs leave no move out.
TEST(Calibrate, AMistypedPulseIsLeftOutOfTheServoMapNamingItsFrame) {
  const auto off_map_warnings = [](const Result& r) {
    std::vector<std::string> named;
    for (const std::string& w : r.warnings) {
      if (w.find("disagrees with the turn its corners show") != std::string::npos) named.push_back(w);
    }
    return named;
  };
  // Seeds 0-3 take both presets and both servos; 4-7 are further draws, which the sanitizers
  // (looking for memory errors, at 14x the time) need not repeat.
#if defined(__SANITIZE_ADDRESS__)
  const int seeds = 4;
#else
  const int seeds = 8;
#endif
  for (int seed = 0; seed < seeds; ++seed) {
    const sim::Scenario s = seed % 2 == 0 ? sim::paper_scenario(std::uint64_t(500 + seed))
                                          : sim::random_scenario(std::uint64_t(500 + seed));
    const Input clean = input_from(s, sim::observe_sweep(s));
    // A frame of one servo's sweep (pan for seeds 0, 1, 4, 5; tilt for the others), moved by 150
    // to 250 us to a value no neighbour has.
    const bool pan = seed % 4 < 2;
    double Frame::*pulse = pan ? &Frame::pan_us : &Frame::tilt_us;
    double Frame::*other = pan ? &Frame::tilt_us : &Frame::pan_us;
    const double rest = (pan ? s.pan_nominal : s.tilt_nominal).rest_us();
    const double other_rest = (pan ? s.tilt_nominal : s.pan_nominal).rest_us();
    sim::Rng rng = sim::stream(std::uint64_t(seed), 91);
    std::vector<std::size_t> sweep;
    for (std::size_t k = 1; k + 1 < clean.frames.size(); ++k) {
      if (clean.frames[k].*other == other_rest && clean.frames[k].*pulse != rest) sweep.push_back(k);
    }
    ASSERT_GE(sweep.size(), 8u);
    const std::size_t k = sweep[std::size_t(sim::uniform(rng, 0.2, 0.8) * double(sweep.size()))];
    Input mistyped = clean;
    const double typed = clean.frames[k].*pulse + (clean.frames[k].*pulse > 1500 ? -1 : 1) * sim::uniform(rng, 150, 250);
    mistyped.frames[k].*pulse = std::round(typed);
    const std::string where = "seed " + std::to_string(seed) + (pan ? " pan" : " tilt") + " frame " +
                              std::to_string(clean.frames[k].frame);
    const ServoMap& truth = pan ? s.truth.pan_servo : s.truth.tilt_servo;
    for (const Method method : {Method::rigid, Method::refined, Method::bundle}) {
      if (method == Method::bundle && seed >= 2) continue;  // the pixel fit: two seeds are enough
      SCOPED_TRACE(where + " " + to_string(method));
      Options options;
      options.method = method;
      const Result a = calibrate(clean, options);
      EXPECT_EQ(off_map_warnings(a).size(), 0u) << off_map_warnings(a)[0];
      const Result b = calibrate(mistyped, options);
      const std::vector<std::string> named = off_map_warnings(b);
      ASSERT_EQ(named.size(), 1u);
      EXPECT_EQ(named[0].rfind("frame " + std::to_string(clean.frames[k].frame) + ": its " + (pan ? "pan" : "tilt") +
                                   " pulse " + std::to_string(int(mistyped.frames[k].*pulse)) + " us disagrees",
                               0),
                0u)
          << named[0];
      const ServoMap& fitted = pan ? b.model.pan_servo : b.model.tilt_servo;
      const double sigma_pct = pan ? b.pan.gain_pct : b.tilt.gain_pct;
      EXPECT_LT(std::abs(fitted.gain_rad_per_us() / truth.gain_rad_per_us() - 1) * 100, 4 * sigma_pct);
      // The axes lose one frame's worth of nothing: the move keeps its own angle in their fit.
      EXPECT_LT(point_error_mm(b.model.pan_axis, s.truth.pan_axis), 4 * b.pan.point_mm);
      EXPECT_LT(point_error_mm(b.model.tilt_axis, s.truth.tilt_axis), 4 * b.tilt.point_mm);
    }
  }
}

// The servos' channels swapped (frames.csv's pan and tilt pulses exchanged, as wiring pan's
// servo to tilt's channel gives): the pan axis comes out along the camera's x axis and the tilt
// along its y, which is told with the angles and with whether diagonal poses test the chain
// (none on the paper preset's cross); the untouched sweep says nothing of it.
TEST(Calibrate, CrossedAxesAreToldWithWhetherDiagonalPosesTestThem) {
  const sim::Scenario s = sim::paper_scenario(5);
  const Input clean = input_from(s, sim::observe_sweep(s));
  const Input swapped = with_channels_swapped(clean);
  const auto crossed = [](const Result& r) -> const Diagnostic* {
    for (const Diagnostic& d : r.diagnostics) {
      if (d.code == Diagnostic::Code::axes_crossed) return &d;
    }
    return nullptr;
  };
  for (const Method method : {Method::linear, Method::rigid}) {
    Options options;
    options.method = method;
    SCOPED_TRACE(to_string(method));
    EXPECT_EQ(crossed(calibrate(clean, options)), nullptr);
    const Result r = calibrate(swapped, options);
    const Diagnostic* d = crossed(r);
    ASSERT_NE(d, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
    EXPECT_GT(d->suggested[0], 80.0);
    EXPECT_GT(d->suggested[1], 80.0);
    EXPECT_EQ(d->count, 0);
    EXPECT_NE(describe(*d).find("and without diagonal poses (both servos off rest) nothing here tests that"), std::string::npos)
        << describe(*d);
  }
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

// The tilt servo stops following its pulses at frame 34 (a mechanical stop, a stall): frames
// 35-38 see the board where 34 did, up to the sensor's noise, while their pulses step on; the
// frames and pulses are named. One frame so (the last, 38 as 37) is a move off the map, left to
// the map's fit.
TEST_F(CalibrateBadInput, AServoThatStopsFollowingItsPulsesPartwayIsNamed) {
  ASSERT_EQ(frame(34).pan_us, 1500.0);
  ASSERT_EQ(frame(38).pan_us, 1500.0);
  const Input clean = input_;
  const auto stick = [&](int from, int to) {
    input_ = clean;
    for (int k = from + 1; k <= to; ++k) {
      frame(k).corners = frame(from).corners;
      for (std::size_t i = 0; i < frame(k).corners.size(); ++i) {
        frame(k).corners[i].camera_m += 2e-4 * Eigen::Vector3d(std::sin(double(7 * k + i)), std::cos(double(3 * k + i)), 0.0);
      }
    }
  };
  stick(34, 38);
  expect("the tilt servo stopped following its pulses: from frame 34 to frame 38 \\(5 frames, [0-9.]+ to [0-9.]+ us\\) the "
         "board's corners stay within 0.[0-9]+ mm of the first's, where the nominal turn would move them about [0-9.]+ mm");
  stick(37, 38);
  EXPECT_EQ(error_of(input_).find("stopped following"), std::string::npos) << error_of(input_);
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

// The pixels run as the rest frame's, the 3D corners turned over (a pose PnP flipped with
// intrinsics far off): the 3D corners are blamed, not the numbering.
TEST_F(CalibrateBadInput, CornersTurnedOverIn3dButNotInTheImage) {
  std::map<std::pair<int, int>, Eigen::Vector3d> at;
  for (const CornerMeasurement& c : frame(12).corners) at[{c.row, c.col}] = c.camera_m;
  for (CornerMeasurement& c : frame(12).corners) {
    ASSERT_TRUE(c.pixel.allFinite());
    c.camera_m = at.at({scenario_.board.rows - 1 - c.row, scenario_.board.cols - 1 - c.col});
  }
  expect("frame 12: its corners run the same way as the rest frame's in the image, but their 3D positions turn the "
         "board over against it: the 3D corners are wrong, not their order \\(placed by PnP, the camera's intrinsics");
}

TEST_F(CalibrateBadInput, PointsThatAreNotTheBoard) {
  for (CornerMeasurement& c : frame(15).corners) c.camera_m *= 1.5;  // a board 1.5 times too big
  expect("frame 15: neighbouring corners are [0-9.]+ mm apart \\(median\\), but the board's squares are 100 mm");
}

/// What every method says of an input: the message each gives, or "(no error)".
std::vector<std::string> errors_of_every_method(const Input& input) {
  std::vector<std::string> messages;
  for (const Method method : {Method::linear, Method::joint, Method::rigid, Method::refined, Method::bundle}) {
    Options options;
    options.method = method;
    try {
      calibrate(input, options);
      messages.push_back(std::string(to_string(method)) + ": (no error)");
    } catch (const Error& e) {
      messages.push_back(std::string(to_string(method)) + ": " + e.what());
    }
  }
  return messages;
}

// What no method can calibrate (issue 28): each refuses it, naming the servo or the frames.
TEST_F(CalibrateBadInput, ADeadServoIsRefusedByEveryMethodNamingIt) {
  // The tilt servo does not follow: its sweep's frames see the board where the rest frame does
  // (with the sensor's noise, as a real camera would).
  const SweepSplit sweeps = split_sweeps(input_.frames, 1500, 1500);
  sim::Rng rng(7);
  for (const int k : sweeps.tilt) {
    frame(k).corners = frame(0).corners;
    for (CornerMeasurement& c : frame(k).corners) c.camera_m.z() += sim::normal(rng, 2e-3);
  }
  for (const std::string& message : errors_of_every_method(input_)) {
    EXPECT_NE(message.find("the tilt servo did not turn the camera"), std::string::npos) << message;
  }
}

TEST_F(CalibrateBadInput, AFrozenCameraIsRefusedByEveryMethod) {
  // Every frame a copy of the rest frame's corners.
  for (Frame& f : input_.frames) f.corners = frame(0).corners;
  for (const std::string& message : errors_of_every_method(input_)) {
    EXPECT_NE(message.find("servo did not turn the camera"), std::string::npos) << message;
    EXPECT_NE(message.find("did the camera's image change"), std::string::npos) << message;
  }
}

TEST_F(CalibrateBadInput, ARepeatedImageIsRefusedByEveryMethodNamingTheFrames) {
  // The camera stopped updating for one frame of the pan sweep: frame 9 shows frame 8's view.
  frame(9).corners = frame(8).corners;
  for (const std::string& message : errors_of_every_method(input_)) {
    EXPECT_NE(message.find("frame 8 and frame 9 have the very same corners, though their pulses differ"), std::string::npos)
        << message;
  }
}

// One corner a metre off (a depth that missed the board), in a swept frame or in the rest frame
// that starts the world's corners: the estimates and their sigmas stay those of the clean input
// (within 20 %), it alone is an outlier, and no warning blames the camera.
TEST_F(CalibrateBadInput, OneGrossOutlierChangesNoSigmaAndBlamesNothing) {
  const Result clean = calibrate(input_);
  for (const int k : {10, 0}) {
    Input bad = input_;
    bad.frames[std::size_t(k)].corners[34].camera_m.z() += 1.0;
    const Result r = calibrate(bad);
    SCOPED_TRACE("frame " + std::to_string(k));
    EXPECT_EQ(r.outlier_corners, clean.outlier_corners + 1);
    EXPECT_TRUE(r.warnings.empty()) << r.warnings[0];
    for (const auto& [a, b] : {std::pair{&r.pan, &clean.pan}, std::pair{&r.tilt, &clean.tilt}}) {
      EXPECT_NEAR(a->direction_deg / b->direction_deg, 1.0, 0.2);
      EXPECT_NEAR(a->point_mm / b->point_mm, 1.0, 0.2);
      EXPECT_NEAR(a->gain_pct / b->gain_pct, 1.0, 0.2);
    }
    EXPECT_LT(point_error_mm(r.model.pan_axis, clean.model.pan_axis), 0.5 * clean.pan.point_mm);
    EXPECT_LT(point_error_mm(r.model.tilt_axis, clean.model.tilt_axis), 0.5 * clean.tilt.point_mm);
  }
}

// Noise-free input has no outliers and says nothing, whatever the method (its residuals are far
// below any noise model: numbers, not a misfit).
TEST(Calibrate, NoiseFreeInputGivesNoWarning) {
  for (const std::uint64_t seed : {3u, 4u}) {
    const sim::Scenario s = sim::random_scenario(seed);
    const Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    for (const Method method : {Method::rigid, Method::refined, Method::bundle}) {
      const Result r = calibrate_by(input, method);
      EXPECT_EQ(r.outlier_corners, 0) << where_of(s, method);
      EXPECT_TRUE(r.warnings.empty()) << where_of(s, method) << ": " << r.warnings[0];
    }
  }
}

TEST_F(CalibrateBadInput, UnknownMethodName) {
  EXPECT_THROW(method_from_string("magic"), InputError);
  EXPECT_EQ(method_from_string("joint"), Method::joint);
}

}  // namespace
}  // namespace pantilt::calib
