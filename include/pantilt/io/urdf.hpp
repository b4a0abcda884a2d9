/// @file urdf.hpp
/// The calibrated rig as URDF for ROS tools, in REP 103/105's conventions:
///   <prefix>base_link             body axes (x forward, y left, z up), fixed to the camera at
///                                 rest, at its optical centre
///   <prefix>pan        revolute   base_link -> <prefix>pan_link
///   <prefix>tilt       revolute   pan_link -> <prefix>tilt_link
///   <prefix>camera     fixed      tilt_link -> <prefix>camera_link (body axes)
///   <prefix>camera_optical  fixed camera_link -> <prefix>camera_optical_frame (OpenCV's optical
///                                 axes: rpy -pi/2 0 -pi/2, the standard rotation)
/// With R the rotation from optical to body axes (x_body = z_opt, y_body = -x_opt, z_body =
/// -y_opt), the calibrated points and directions are written as R p and R n, so that
///   base_link_T_camera_optical_frame(pan, tilt) = R world_T_camera(pan, tilt):
///   pan joint: origin R p_pan, axis R n_pan; tilt joint: origin R (p_tilt - p_pan), axis
///   R n_tilt; camera joint: origin -R p_tilt. Joint positions are the calibration's servo
///   angles (rad); the limits are the servo pulse limits through the calibrated maps.
#pragma once

#include <string>

#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::io {

struct UrdfOptions {
  /// Put before every link and joint name ("left_" gives left_base_link), so that two rigs
  /// fit in one robot: empty or a ROS name part (a letter, then letters, digits, '_').
  std::string prefix;
  std::string robot_name = "pantilt";
  /// The joints' effort limit (N m): a standard-size hobby servo (MG996R-class) gives about
  /// 1 N m; a micro servo (SG90) about 0.2.
  double effort_n_m = 1.0;
  /// The joints' velocity limit (rad/s): a hobby servo's no-load speed, 0.1-0.2 s per 60 deg,
  /// is 5-10 rad/s.
  double velocity_rad_s = 5.0;
};

/// Throws InputError, saying what is wrong, for a prefix or robot name that is not
/// a ROS name, or an effort or velocity that is not positive and finite.
void check_urdf_options(const UrdfOptions& options);

/// The URDF text; throws as check_urdf_options does.
std::string format_urdf(const PanTiltModel& model, const UrdfOptions& options = {});

}  // namespace pantilt::io
