// Tracking's parts (capture/tracking.hpp, targets.hpp): the servos' pulses over time, the
// world-frame filter, the tracker's steps on their own, a user's detection lines, and the latency
// tool on the synthetic rig (a few frames). The runs on the synthetic rig against the truth are
// tracking_sim_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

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

/// A camera without distortion, its principal point at the image's centre.
PinholeCamera centred_camera(int width, int height, double focal_px) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = focal_px;
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  return camera;
}

// An AprilTag (36h11, through OpenCV's aruco module) printed 15 cm a side, seen 1.5 m away
// straight ahead: its centre where it is drawn and its range from its pose.
TEST(MarkerDetector, FindsAnAprilTagAndItsRange) {
  if (!have_aruco()) GTEST_SKIP() << "built without OpenCV's aruco module";
  const PinholeCamera camera = centred_camera(960, 540, 800);
  // 15 cm at 1.5 m: 80 px a side, in a white margin of two modules (OpenCV's detector misses a
  // marker this size with one: 10 px).
  const cv::Mat tag = marker_image("APRILTAG_36h11", 11, 80, 20);
  cv::Mat image(camera.height, camera.width, CV_8UC3, cv::Scalar(128, 128, 128));
  const int x0 = 300, y0 = 200;  // the tag's black square's top left
  tag.copyTo(image(cv::Rect(x0 - 20, y0 - 20, tag.cols, tag.rows)));
  CapturedFrame frame;
  frame.color = image;
  const std::optional<Detection> found = aruco_detector("APRILTAG_36h11", 11, 0.15, camera)(frame);
  ASSERT_TRUE(found.has_value());
  EXPECT_LT((found->pixel_px - Eigen::Vector2d(x0 + 39.5, y0 + 39.5)).norm(), 0.5);
  ASSERT_TRUE(found->range_m.has_value());
  // Its centre 1.5 m along the optical axis, off it by the offset from the principal point.
  const double expected = 1.5 * std::hypot(1.0, std::hypot(x0 + 39.5 - camera.cx, y0 + 39.5 - camera.cy) / 800);
  EXPECT_NEAR(*found->range_m, expected, 0.02 * expected);
  EXPECT_FALSE(aruco_detector("APRILTAG_36h11", 12, 0.15, camera)(frame).has_value());  // another id
  EXPECT_THROW(aruco_detector("APRILTAG_99", 1, 0.15, camera), InputError);
}

// A face (OpenCV's frontal-face Haar cascade, Debian's opencv-data) in a real photograph: Grace
// Hopper's portrait, which Debian's python-matplotlib-data ships (scripts/setup installs both).
// Her face's box is 222 px wide at (155, 105) in the 512 x 600 image (OpenCV's own detector, the
// same cascade and scale step, run once in Python).
TEST(FaceDetector, FindsAFaceInAPhotographAndTellsAMissingCascade) {
  const std::string photo = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg";
  ASSERT_TRUE(std::filesystem::exists(photo)) << photo << " is missing (python-matplotlib-data: scripts/setup installs it)";
  ASSERT_TRUE(std::filesystem::exists(kFaceCascade)) << kFaceCascade << " is missing (opencv-data: scripts/setup installs it)";
  CapturedFrame frame;
  frame.color = cv::imread(photo, cv::IMREAD_COLOR);
  ASSERT_FALSE(frame.color.empty());
  const PinholeCamera camera = centred_camera(512, 600, 600);
  const std::optional<Detection> face = face_detector(kFaceCascade, 0.15, camera)(frame);
  ASSERT_TRUE(face.has_value());
  EXPECT_LT((face->pixel_px - Eigen::Vector2d(155 + 110.5, 105 + 110.5)).norm(), 15.0) << face->pixel_px.transpose();
  ASSERT_TRUE(face->range_m.has_value());
  EXPECT_NEAR(*face->range_m, 600 * 0.15 / 222, 0.1 * 600 * 0.15 / 222);
  frame.color.setTo(cv::Scalar(128, 128, 128));
  EXPECT_FALSE(face_detector(kFaceCascade, 0.15, camera)(frame).has_value());
  try {
    face_detector("/no/such/cascade.xml", 0.15, camera);
    ADD_FAILURE() << "a missing cascade was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("opencv-data"), std::string::npos) << e.what();
  }
}

TEST(DetectionLine, ReadsAUsersDetectorAndNamesWhatIsWrong) {
  DetectionLine d = parse_detection_line(R"({"u": 700.5, "v": 300.25, "range_m": 2.1, "time_s": 12.5})", "stdin:1");
  ASSERT_TRUE(d.seen.has_value());
  EXPECT_EQ(d.seen->pixel_px, Eigen::Vector2d(700.5, 300.25));
  EXPECT_EQ(*d.seen->range_m, 2.1);
  EXPECT_FALSE(d.seen->depth_m.has_value());
  EXPECT_EQ(d.time_s, 12.5);
  EXPECT_FALSE(parse_detection_line("{}", "stdin:2").seen.has_value());
  EXPECT_FALSE(parse_detection_line("null", "stdin:2").seen.has_value());
  EXPECT_FALSE(parse_detection_line("  ", "stdin:2").seen.has_value());
  EXPECT_TRUE(std::isnan(parse_detection_line(R"({"time_s": null})", "x").time_s));
  const auto told = [](const std::string& line) {
    try {
      parse_detection_line(line, "stdin:7");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(told(R"({"u": 1})").find("stdin:7: \"u\" and \"v\" come together"), std::string::npos) << told(R"({"u": 1})");
  EXPECT_NE(told(R"({"u": 1, "v": x})").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(told(R"({"u": 1, "v": 2, "depth_m": -1})").find("\"depth_m\" must be positive"), std::string::npos);
  EXPECT_NE(told(R"([1, 2])").find("not a JSON object"), std::string::npos);
  EXPECT_NE(told(R"({"u": 1, "v": 2} extra)").find("text after the object"), std::string::npos);
  EXPECT_NE(told(R"({"u": 1, "v": 2)").find("not closed"), std::string::npos);
}

}  // namespace
}  // namespace pantilt::capture
