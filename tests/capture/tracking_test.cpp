// Tracking (capture/tracking.hpp) on the synthetic rig (capture/sim_tracking.hpp): a slewing
// board with the true servos' settling, a rendered moving disc, a simulated clock. Accuracy is
// measured against the truth the sim camera keeps (where the target really was at each exposure).
#include "pantilt/capture/tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/capture/targets.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/sim/presets.hpp"

namespace pantilt::capture {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(SlewingServo, MovesAtItsSpeedAfterItsLatencyAndRemembersThePast) {
  SlewingServo servo(1500.0, 4000.0, 0.02);
  servo.command(1700.0, 1.0);
  EXPECT_DOUBLE_EQ(servo.pulse_at(1.01), 1500.0);          // not started yet
  EXPECT_DOUBLE_EQ(servo.pulse_at(1.02 + 0.025), 1600.0);  // 100 us in 25 ms
  EXPECT_DOUBLE_EQ(servo.arrival_s(), 1.02 + 0.05);
  EXPECT_EQ(servo.direction_at(1.05), 1.0);
  servo.command(1600.0, 1.03);  // reversed mid-way: from where it is at 1.05 (1620 us)
  EXPECT_DOUBLE_EQ(servo.pulse_at(1.05), 1620.0);
  EXPECT_EQ(servo.direction_at(1.06), -1.0);
  EXPECT_DOUBLE_EQ(servo.pulse_at(1.2), 1600.0);
  EXPECT_DOUBLE_EQ(servo.pulse_at(1.04), 1580.0);  // the past is kept: the first move then
  EXPECT_EQ(servo.direction_at(1.04), 1.0);
  EXPECT_THROW(SlewingServo(1500.0, 0.0, 0.0), InputError);
}

TEST(TargetFilter, EstimatesAConstantVelocityAndRestartsOnAJump) {
  TargetFilter filter;
  sim::Rng rng = sim::stream(5, 1);
  const Eigen::Vector3d velocity(0.3, -0.1, 0.05);
  const Eigen::Matrix3d covariance = 1e-6 * Eigen::Matrix3d::Identity();  // 1 mm
  for (int k = 0; k <= 60; ++k) {
    const double t = k / 30.0;
    const Eigen::Vector3d noise(sim::normal(rng, 1e-3), sim::normal(rng, 1e-3), sim::normal(rng, 1e-3));
    const bool restarted = filter.update(Eigen::Vector3d(0, 0, 2) + velocity * t + noise, covariance, t);
    EXPECT_EQ(restarted, k == 0);
  }
  // Within 3 sigma of the filter's own covariance, per axis.
  const Eigen::Vector3d velocity_error = filter.velocity_m_s() - velocity;
  const Eigen::Vector3d position_error = filter.position_at(2.5) - (Eigen::Vector3d(0, 0, 2) + velocity * 2.5);
  for (int k = 0; k < 3; ++k) {
    EXPECT_LT(std::abs(velocity_error[k]), 3.0 * std::sqrt(filter.velocity_covariance()(k, k))) << k;
    EXPECT_LT(std::abs(position_error[k]), 3.0 * std::sqrt(filter.position_covariance_at(2.5)(k, k))) << k;
  }
  EXPECT_LT(velocity_error.norm(), 0.1);
  EXPECT_TRUE(filter.update(Eigen::Vector3d(-1, 0, 2), covariance, 2.034));  // a jump of a metre and more
  EXPECT_LT(filter.velocity_m_s().norm(), 1e-12);
}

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

// Out of view for a while: the pose is held (no commands once the coasting ends), and tracking
// resumes where the target shows again.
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

TEST(Tracker, ALostTargetIsHeldAndFoundAgain) {
  const sim::Scenario s = half_size("paper", 1);
  const PanTiltModel model = sim::true_calibration(s);
  Tracker tracker(model, TrackerOptions{}, model.pan_servo.rest_us(), model.tilt_servo.rest_us(), 0.0);
  const Eigen::Vector2d centre = model.camera.principal_point();
  Detection seen;
  seen.pixel_px = centre + Eigen::Vector2d(40, 0);
  seen.range_m = 2.0;
  TrackCommand c = tracker.step(seen, 0.0, 0.05);
  EXPECT_TRUE(c.move);
  EXPECT_EQ(c.state, "restarted");
  for (int k = 1; k <= 30; ++k) c = tracker.step(std::nullopt, k / 30.0, k / 30.0 + 0.05);
  EXPECT_FALSE(c.move);
  EXPECT_EQ(c.state, "lost");
  const double held_pan_us = c.pan_us;
  seen.pixel_px = centre - Eigen::Vector2d(0, 60);  // found again elsewhere
  c = tracker.step(seen, 31 / 30.0, 31 / 30.0 + 0.05);
  EXPECT_TRUE(c.move);
  EXPECT_NE(c.tilt_us, tracker.pose_at(0.0).tilt_rad);
  EXPECT_EQ(c.pan_us, held_pan_us);
}

// The camera's own turn is not the target's motion: a still target seen while the rig turns (its
// pixel moving across the image) is the same world point at every frame.
TEST(Tracker, TheCamerasOwnMotionIsNotTheTargets) {
  const sim::Scenario s = half_size("paper", 3);
  const PanTiltModel model = sim::true_calibration(s);
  Tracker tracker(model, TrackerOptions{}, model.pan_servo.rest_us(), model.tilt_servo.rest_us(), 0.0);
  const Eigen::Vector3d target(0.3, -0.1, 2.0);
  // The tracker's own command turns the rig; frames exposed while it slews see the target move.
  Detection seen;
  seen.range_m = target.norm();
  seen.pixel_px = model.camera.project(target);
  const TrackCommand c = tracker.step(seen, 0.0, 0.05);
  ASSERT_TRUE(c.move);
  for (double t = 0.06; t < 0.2; t += 0.01) {
    const JointAngles at = tracker.pose_at(t);
    const Eigen::Vector3d in_camera = model.camera_from_world(target, at.pan_rad, at.tilt_rad);
    seen.pixel_px = model.camera.project(in_camera);
    seen.range_m = in_camera.norm();
    const Eigen::Vector3d world = tracker.world_point(seen, t).first;
    EXPECT_LT((world - target).norm(), 1e-6) << "at " << t << " s";
  }
}

// The latency tool on the simulated board: a command starts the servo 20 ms later; the first
// frame exposed after that shows it, so the measurement lies within one frame after 20 ms.
TEST(Tracker, MeasuresTheCommandLatencyToWithinAFrame) {
  const sim::Scenario s = half_size("paper", 1);
  SimSlewingBoard board(s, 4400.0, 0.02);
  TargetMotion still;
  still.azimuth_deg = 3.0;
  SimTargetCamera camera(s, board, still);
  const LatencyMeasurement m = measure_latency(board, camera);
  std::printf("latency: %.1f ms (frames %.1f ms apart, %d frames)\n", m.command_to_motion_s * 1e3, m.frame_period_s * 1e3, m.frames);
  EXPECT_TRUE(m.stamped);
  EXPECT_NEAR(m.frame_period_s, 1.0 / 30, 1e-9);
  EXPECT_GE(m.command_to_motion_s, 0.02);
  EXPECT_LE(m.command_to_motion_s, 0.02 + m.frame_period_s + 1e-9);
}

}  // namespace
}  // namespace pantilt::capture
