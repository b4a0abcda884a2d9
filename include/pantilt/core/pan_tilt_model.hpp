/// @file pan_tilt_model.hpp
/// The pan-tilt rig: two rotation axes expressed in the world (rest camera) frame, the two
/// servo maps and the camera. Forward kinematics per the paper's Eq. 9, tilt then pan:
///   p_world = T_pan R_pan(pan) T_pan^-1 T_tilt R_tilt(tilt) T_tilt^-1 p_camera,
/// because the tilt servo rides on the pan arm. At pan = tilt = 0 the camera frame is the
/// world frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pantilt/core/pinhole_camera.hpp"
#include "pantilt/core/rotation_axis.hpp"
#include "pantilt/core/servo_map.hpp"

namespace pantilt {

/// Joint angles in radians (pan about the pan axis, tilt about the tilt axis).
struct JointAngles {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

template <typename Scalar>
struct PanTiltModel {
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

  RotationAxis<Scalar> pan_axis;
  RotationAxis<Scalar> tilt_axis;
  ServoMap<Scalar> pan_servo;
  ServoMap<Scalar> tilt_servo;
  PinholeCamera<Scalar> camera;

  /// The pose of the camera at (pan, tilt): maps points in the camera frame to the world.
  Isometry3 world_T_camera(const Scalar& pan_rad, const Scalar& tilt_rad) const {
    return pan_axis.isometry(pan_rad) * tilt_axis.isometry(tilt_rad);
  }

  Vector3 world_from_camera(const Vector3& p_camera, const Scalar& pan_rad, const Scalar& tilt_rad) const {
    return pan_axis.rotate(tilt_axis.rotate(p_camera, tilt_rad), pan_rad);
  }

  Vector3 camera_from_world(const Vector3& p_world, const Scalar& pan_rad, const Scalar& tilt_rad) const {
    return tilt_axis.rotate(pan_axis.rotate(p_world, -pan_rad), -tilt_rad);
  }

  /// The joint angles the servo maps give for commanded pulses.
  JointAngles angles_from_pulses(double pan_us, double tilt_us) const {
    return {double(pan_servo.angle_rad(pan_us)), double(tilt_servo.angle_rad(tilt_us))};
  }

  /// The rig the ideal model assumes (SPCM-style, Li et al. 2015): both axes through the
  /// optical centre, pan along the camera's y axis and tilt along its x axis. The signs of
  /// the directions are chosen by the caller (a servo turns one way or the other).
  static PanTiltModel ideal(const PinholeCamera<Scalar>& camera, const ServoMap<Scalar>& pan_servo,
                            const ServoMap<Scalar>& tilt_servo, Scalar pan_sign = Scalar(1),
                            Scalar tilt_sign = Scalar(1)) {
    return PanTiltModel{RotationAxis<Scalar>(Vector3::UnitY() * pan_sign, Vector3::Zero()),
                        RotationAxis<Scalar>(Vector3::UnitX() * tilt_sign, Vector3::Zero()),
                        pan_servo, tilt_servo, camera};
  }

  template <typename Other>
  PanTiltModel<Other> cast() const {
    return PanTiltModel<Other>{pan_axis.template cast<Other>(), tilt_axis.template cast<Other>(),
                               pan_servo.template cast<Other>(), tilt_servo.template cast<Other>(),
                               camera.template cast<Other>()};
  }
};

using PanTiltModeld = PanTiltModel<double>;

}  // namespace pantilt
