/// @file pan_tilt_model.hpp
/// The pan-tilt rig: two rotation axes expressed in the world (rest camera) frame, the two
/// servo maps and the camera. Forward kinematics per the paper's Eq. 9, tilt then pan:
///   p_world = T_pan R_pan(pan) T_pan^-1 T_tilt R_tilt(tilt) T_tilt^-1 p_camera,
/// because the tilt servo rides on the pan arm. At pan = tilt = 0 the camera frame is the
/// world frame. The chain itself is the geometry kernel's (core/detail/geometry.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <utility>

#include "pantilt/core/detail/geometry.hpp"
#include "pantilt/core/pinhole_camera.hpp"
#include "pantilt/core/rotation_axis.hpp"
#include "pantilt/core/servo_map.hpp"

namespace pantilt {

/// Joint angles in radians (pan about the pan axis, tilt about the tilt axis).
struct JointAngles {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

struct PanTiltModel {
  using Vector3 = Eigen::Vector3d;
  using Isometry3 = Eigen::Isometry3d;

  RotationAxis pan_axis;
  RotationAxis tilt_axis;
  ServoMap pan_servo;
  ServoMap tilt_servo;
  PinholeCamera camera;

  /// The pose of the camera at (pan, tilt): maps points in the camera frame to the world.
  Isometry3 world_T_camera(double pan_rad, double tilt_rad) const {
    return pan_axis.isometry(pan_rad) * tilt_axis.isometry(tilt_rad);
  }

  Vector3 world_from_camera(const Vector3& p_camera, double pan_rad, double tilt_rad) const {
    return detail::world_from_camera(pan_axis.point(), pan_axis.direction(), tilt_axis.point(), tilt_axis.direction(),
                                     pan_rad, tilt_rad, p_camera);
  }

  Vector3 camera_from_world(const Vector3& p_world, double pan_rad, double tilt_rad) const {
    return detail::camera_from_world(pan_axis.point(), pan_axis.direction(), tilt_axis.point(), tilt_axis.direction(),
                                     pan_rad, tilt_rad, p_world);
  }

  /// The joint angles the servo maps give for commanded pulses.
  JointAngles angles_from_pulses(double pan_us, double tilt_us) const {
    return {pan_servo.angle_rad(pan_us), tilt_servo.angle_rad(tilt_us)};
  }

  /// The joint angles the servos settle at when they arrive at the pulses from below (half
  /// their backlash short: the inverse of ServoMap::pulse_from_below_us), as every aimed move does.
  JointAngles angles_from_below(double pan_us, double tilt_us) const {
    return {pan_servo.angle_rad(pan_us - pan_servo.backlash_us() / 2),
            tilt_servo.angle_rad(tilt_us - tilt_servo.backlash_us() / 2)};
  }

  /// The rig the ideal model assumes (SPCM-style, Li et al. 2015): both axes through the
  /// optical centre, pan along the camera's y axis and tilt along its x axis. The signs of
  /// the directions are chosen by the caller (a servo turns one way or the other).
  static PanTiltModel ideal(const PinholeCamera& camera, const ServoMap& pan_servo,
                            const ServoMap& tilt_servo, double pan_sign = 1.0,
                            double tilt_sign = 1.0) {
    return PanTiltModel{RotationAxis(Vector3::UnitY() * pan_sign, Vector3::Zero()),
                        RotationAxis(Vector3::UnitX() * tilt_sign, Vector3::Zero()),
                        pan_servo, tilt_servo, camera};
  }

};

/// The axis directions of a model's ideal counterpart: camera y for pan and x for tilt, with
/// the signs of the model's own directions.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> ideal_directions(const PanTiltModel& model) {
  return {Eigen::Vector3d::UnitY() * (model.pan_axis.direction().y() < 0.0 ? -1.0 : 1.0),
          Eigen::Vector3d::UnitX() * (model.tilt_axis.direction().x() < 0.0 ? -1.0 : 1.0)};
}

/// The ideal counterpart of a model: axes through the optical centre along ideal_directions,
/// and the model's servos and camera.
inline PanTiltModel ideal_counterpart(const PanTiltModel& model) {
  const auto [pan, tilt] = ideal_directions(model);
  return PanTiltModel::ideal(model.camera, model.pan_servo, model.tilt_servo, pan.y(), tilt.x());
}

}  // namespace pantilt
