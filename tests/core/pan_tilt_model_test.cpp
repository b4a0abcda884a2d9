// PanTiltModel: forward kinematics per the paper's Eq. 9 (tilt first, then pan, both axes in the
// rest frame), world <-> camera, and the ideal model.
#include "pantilt/core/pan_tilt_model.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pantilt/sim/presets.hpp"
#include "support/eigen_near.hpp"

namespace pantilt {
namespace {

using Eigen::Vector3d;

TEST(PanTiltModel, RestPoseIsTheWorldFrame) {
  const PanTiltModel model = sim::paper_model();
  EXPECT_EIGEN_NEAR(model.world_T_camera(0, 0).matrix(), Eigen::Matrix4d::Identity(), 1e-15);
}

TEST(PanTiltModel, WorldAndCameraAreInverse) {
  std::mt19937_64 rng(9);
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    const double pan = sim::uniform(rng, -1.5, 1.5);
    const double tilt = sim::uniform(rng, -0.8, 0.8);
    const Vector3d p(sim::uniform(rng, -1, 1), sim::uniform(rng, -1, 1), sim::uniform(rng, 0.5, 5));
    EXPECT_EIGEN_NEAR(model.camera_from_world(model.world_from_camera(p, pan, tilt), pan, tilt), p, 1e-13);
    EXPECT_EIGEN_NEAR(model.world_T_camera(pan, tilt) * p, model.world_from_camera(p, pan, tilt), 1e-13);
    EXPECT_EIGEN_NEAR((model.world_T_camera(pan, tilt).inverse() * p).eval(),
                      model.camera_from_world(p, pan, tilt), 1e-13);
  }
}

TEST(PanTiltModel, IdealModelTiltsFirstThenPans) {
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  const PanTiltModel ideal = PanTiltModel::ideal(camera, ServoMap(), ServoMap());
  const double pan = 0.7;
  const double tilt = 0.3;
  // R_y(pan) R_x(tilt) z: tilting first raises the axis (toward -y), then panning swings it.
  const Vector3d optical_axis = ideal.world_T_camera(pan, tilt).linear() * Vector3d::UnitZ();
  EXPECT_EIGEN_NEAR(optical_axis,
                    Vector3d(std::sin(pan) * std::cos(tilt), -std::sin(tilt), std::cos(pan) * std::cos(tilt)),
                    1e-15);
  EXPECT_EIGEN_NEAR(ideal.world_T_camera(pan, tilt).translation(), Vector3d::Zero(), 1e-15);
}

TEST(PanTiltModel, PanSweepMovesStaticPointsOnCirclesAboutThePanAxis) {
  const PanTiltModel model = sim::paper_model();
  const Vector3d corner(0.3, -0.2, 2.0);  // a board corner fixed in the world
  const RotationAxis& axis = model.pan_axis;
  const double radius = (corner - axis.point()).cross(axis.direction()).norm();
  const double height = corner.dot(axis.direction());
  for (double pan = -1.5; pan <= 1.5; pan += 0.1) {
    const Vector3d seen = model.camera_from_world(corner, pan, 0.0);
    EXPECT_NEAR((seen - axis.point()).cross(axis.direction()).norm(), radius, 1e-13);
    EXPECT_NEAR(seen.dot(axis.direction()), height, 1e-13);
  }
}

TEST(PanTiltModel, PaperAxesMappedFromKinectToOpenCv) {
  const PanTiltModel model = sim::paper_model();
  // Kinect (x left, y up) -> OpenCV (x right, y down): the pan axis points about -y (up).
  EXPECT_NEAR(model.pan_axis.direction().y(), -0.982956803, 1e-6);
  EXPECT_NEAR(model.tilt_axis.direction().x(), -0.998429941, 1e-6);
  // The canonical points are still on the table's lines.
  const Vector3d pan_point_mm(82.414993286, 458.764739990, 108.336227417);
  EXPECT_NEAR((pan_point_mm * 1e-3 - model.pan_axis.point()).cross(model.pan_axis.direction()).norm(), 0.0,
              1e-9);
}

// angles_from_below is the inverse of the pulses an aim commands (pulse_from_below_us).
TEST(PanTiltModel, AnglesFromBelowInvertThePulsesFromBelow) {
  PanTiltModel model = sim::paper_model();
  model.pan_servo = model.pan_servo.with_backlash(4.0);
  model.tilt_servo = model.tilt_servo.with_backlash(2.5);
  for (const double angle : {-0.3, -0.05, 0.0, 0.12, 0.4}) {
    const JointAngles at =
        model.angles_from_below(model.pan_servo.pulse_from_below_us(angle), model.tilt_servo.pulse_from_below_us(angle / 2));
    EXPECT_NEAR(at.pan_rad, angle, 1e-12);
    EXPECT_NEAR(at.tilt_rad, angle / 2, 1e-12);
  }
}

}  // namespace
}  // namespace pantilt
