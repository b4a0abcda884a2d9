// Tracking (capture/tracking.hpp) on the synthetic rig (capture/sim_tracking.hpp): a slewing
// board with the true servos' settling, a rendered moving disc or marker, a simulated clock.
// Accuracy is measured against the truth the sim camera keeps (where the target really was at
// each exposure). Rendering hundreds of frames: label slow (not under the sanitizers).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/capture/targets.hpp"
#include "pantilt/capture/tracking.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/sim/presets.hpp"

namespace pantilt::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

sim::Scenario half_size(const std::string& preset, std::uint64_t seed) {
  sim::Scenario s = sim::scenario_by_name(preset, seed);
  s.truth.camera = s.truth.camera.resized(0.5);
  return s;
}

/// Tracks `motion` for `duration_s` with pantilt's tracker (the true calibration: the tracker's
/// own error is under test, not the calibration's), or with the PID baseline when gains are given.
SimTrackingRun track(const sim::Scenario& s, const TargetMotion& motion, double duration_s,
                     const std::optional<PidGains>& pid = {}, SimTrackingOptions options = {},
                     TrackerOptions tracker = {}) {
  const PanTiltModel model = device::within_board_limits(sim::true_calibration(s), device::ServoLimits{600, 2400, 600, 2400});
  const double rest_pan = model.pan_servo.rest_us(), rest_tilt = model.tilt_servo.rest_us();
  options.duration_s = duration_s;
  std::unique_ptr<TrackController> controller;
  if (pid) {
    controller = std::make_unique<PixelPid>(model, *pid, *pid, std::nullopt, rest_pan, rest_tilt);
  } else {
    tracker.slew_us_per_s = options.slew_us_per_s;
    tracker.command_latency_s = options.command_latency_s;
    tracker.detection_sigma_px = std::max(0.05, options.camera.detection_sigma_px);
    controller = std::make_unique<Tracker>(model, tracker, rest_pan, rest_tilt, 0.0);
  }
  return run_sim_tracking(s, motion, *controller, model.camera, options);
}

// A still target: aimed at once, then left alone (the dead zone holds the servos: no hunting),

// within the floor of the servos' settling and the dead zone (2 us ~ 1.7 px here), over seeds.

TEST(Tracker, AStillTargetGetsNoCommandsOnceAimedAt) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const sim::Scenario s = half_size("paper", seed);
    TargetMotion still;
    still.azimuth_deg = 2.0 * double(seed) + 2.0;
    still.elevation_deg = -3.0;
    const SimTrackingRun run = track(s, still, 4.0);
    std::printf("seed %d: still target: %.1f commands/s in the first second, %.2f after; %.2f px rms after 1 s\n", int(seed),
                run.commands_per_s(0, 1), run.commands_per_s(1, 4), run.rms_px(1, 4));
    // At most one correction once the frames' mean shows the first aim's miss (a single frame's
    // detection and the first move's settling) beyond the dead zone; then none.
    EXPECT_LE(run.commands_per_s(1.0, 4.0) * 3.0, 1.0 + 1e-9);
    EXPECT_LT(run.rms_px(1, 4), 3.0);
  }
}

// Constant angular velocity: no steady lag (the latency and slew are led), and well below the

// hobby PID's error on the same rig.

TEST(Tracker, FollowsAConstantVelocityTargetWithoutLagAndBeatsThePixelPid) {
  const sim::Scenario s = half_size("paper", 1);
  for (const double rate : {10.0, 30.0}) {
    const TargetMotion moving = target_motion("constant:" + std::to_string(rate));
    const double from_s = moving.at_s + 0.5, end_s = moving.stop_s;
    const SimTrackingRun ours = track(s, moving, end_s);
    const SimTrackingRun pid = track(s, moving, end_s, PidGains{0.3, 0.0, 0.0});
    std::printf("%.0f deg/s: tracker %.2f px rms (%.3f deg, mean u %.2f px); pid %.2f px (%.3f deg, mean u %.2f px)\n", rate,
                ours.rms_px(from_s, end_s), ours.rms_deg(from_s, end_s), ours.mean_u_px(from_s, end_s), pid.rms_px(from_s, end_s),
                pid.rms_deg(from_s, end_s), pid.mean_u_px(from_s, end_s));
    // The floor: the servos' settling and the dead zone, ~1.7 px; one frame of motion is 3 px (10 deg/s) to 9 px.
    EXPECT_LT(ours.rms_px(from_s, end_s), 3.0);
    EXPECT_LT(std::abs(ours.mean_u_px(from_s, end_s)), 1.0);
    EXPECT_LT(ours.rms_px(from_s, end_s), 0.5 * pid.rms_px(from_s, end_s));
  }
}

// A 20 deg step: no overshoot, settled within the slew time (222 us at 4400 us/s: 50 ms), the

// latencies (20 + 50 ms) and two frames.

TEST(Tracker, StepsWithoutOvershootAndSettlesWithinTheSlewAndTwoFrames) {
  const sim::Scenario s = half_size("paper", 1);
  const TargetMotion step = target_motion("step:20");
  const SimTrackingRun run = track(s, step, 2.5);
  std::printf("step 20 deg: overshoot %.3f deg, settled within 2 %% after %.3f s, %d moves\n", run.overshoot_deg(),
              run.settling_s(), run.moves);
  EXPECT_LT(run.overshoot_deg(), 0.5);
  EXPECT_LE(run.settling_s(), 0.05 + 0.07 + 2.0 / 30.0 + 1e-9);
}

// The latency the tracker knows adds no lag: 40 to 200 ms between exposure and arrival, the

// frames stamped with their exposure. What grows is the prediction's own noise (the velocity's

// sigma times the longer horizon), not a lag that grows with the latency (a PID's would).

TEST(Tracker, KnownLatencyDoesNotGrowTheError) {
  const sim::Scenario s = half_size("paper", 2);
  const TargetMotion moving = target_motion("constant:20");
  const double from_s = moving.at_s + 0.6, end_s = moving.stop_s;
  std::vector<double> errors, lags;
  for (const double latency_s : {0.04, 0.2}) {
    SimTrackingOptions options;
    options.camera.latency_s = latency_s;
    const SimTrackingRun run = track(s, moving, end_s, {}, options);
    errors.push_back(run.rms_px(from_s, end_s));
    lags.push_back(run.mean_u_px(from_s, end_s));
    std::printf("latency %.0f ms: %.2f px rms, mean u %.2f px\n", latency_s * 1e3, errors.back(), run.mean_u_px(from_s, end_s));
  }
  EXPECT_LT(std::abs(lags[0]), 1.0);
  EXPECT_LT(std::abs(lags[1]), 1.5);  // 20 deg/s x 200 ms would be 37 px of lag unled
  EXPECT_LT(errors[1], 3.0 * errors[0]);
}

// A 20 ms exposure blurs the disc along its motion (at 30 deg/s, 10 px at half size) and along

// the camera's own moves within it; the blob's centre is the blur's, which the tracker that knows

// the exposure takes with the mean pose over it: tracked as well as a sharp one.

TEST(Tracker, FollowsThroughTheExposuresBlur) {
  const sim::Scenario s = half_size("paper", 1);
  const TargetMotion moving = target_motion("constant:30");
  const double from_s = moving.at_s + 0.5, end_s = moving.stop_s;
  SimTrackingOptions sharp, blurred;
  blurred.camera.exposure_s = 0.02;
  TrackerOptions knows;
  knows.exposure_s = 0.02;
  const double a = track(s, moving, end_s, {}, sharp).rms_px(from_s, end_s);
  const double b = track(s, moving, end_s, {}, blurred, knows).rms_px(from_s, end_s);
  std::printf("30 deg/s: sharp %.2f px, 20 ms exposure %.2f px\n", a, b);
  EXPECT_LT(b, a + 1.0);
}

// An ArUco marker (OpenCV's aruco module) as the target: found in the rendered frames with its

// range from its pose, and followed as the disc is.

TEST(Tracker, FollowsAnArucoMarker) {
  if (!have_aruco()) GTEST_SKIP() << "built without OpenCV's aruco module";
  const sim::Scenario s = half_size("paper", 2);
  SimTrackingOptions options;
  options.camera.marker_id = 7;
  options.camera.diameter_m = 0.2;
  {
    SimSlewingBoard board(s, 4400.0, 0.02);
    TargetMotion still;
    still.azimuth_deg = 4.0;
    still.range_m = 2.5;
    SimTargetCamera camera(s, board, still, options.camera);
    const CapturedFrame frame = camera.grab();
    const std::optional<Detection> found = camera.detector(s.truth.camera)(frame);
    ASSERT_TRUE(found.has_value());
    ASSERT_TRUE(camera.truth().back().pixel_px.has_value());
    EXPECT_LT((found->pixel_px - *camera.truth().back().pixel_px).norm(), 1.0);  // 0.2 px of drawn noise
    ASSERT_TRUE(found->range_m.has_value());
    EXPECT_NEAR(*found->range_m, 2.5, 0.05 * 2.5);
  }
  const TargetMotion moving = target_motion("constant:10");
  const SimTrackingRun run = track(s, moving, moving.stop_s, {}, options);
  std::printf("ArUco marker at 10 deg/s: %.2f px rms, mean u %.2f px\n", run.rms_px(moving.at_s + 0.5, moving.stop_s),
              run.mean_u_px(moving.at_s + 0.5, moving.stop_s));
  EXPECT_LT(run.rms_px(moving.at_s + 0.5, moving.stop_s), 3.0);
}

// An accelerating target (a sinusoid of 10 deg, 4 s) and a random wander: the constant-velocity

// filter follows both well below the PID's error.

TEST(Tracker, FollowsASinusoidAndARandomWalk) {
  const sim::Scenario s = half_size("paper", 2);
  for (const char* spec : {"sinusoid:10", "random:10"}) {
    const TargetMotion m = target_motion(spec);
    const SimTrackingRun ours = track(s, m, 6.0);
    const SimTrackingRun pid = track(s, m, 6.0, PidGains{0.3, 0.0, 0.0});
    std::printf("%s: tracker %.2f px rms, pid %.2f px\n", spec, ours.rms_px(1, 6), pid.rms_px(1, 6));
    EXPECT_LT(ours.rms_px(1, 6), 4.0);
    EXPECT_LT(ours.rms_px(1, 6), 0.5 * pid.rms_px(1, 6));
  }
}

// Out of view for a while: the pose is held (no commands once the coasting ends), and tracking

// resumes where the target shows again.

// The camera's own turn is not the target's motion: a still target seen while the rig turns (its

// pixel moving across the image) is the same world point at every frame.

// The latency tool on the simulated board: a command starts the servo 20 ms later; the first

// frame exposed after that shows it, so the measurement lies within one frame after 20 ms.

}  // namespace
}  // namespace pantilt::capture
