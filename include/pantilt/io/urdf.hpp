/// @file urdf.hpp
/// The calibrated rig as URDF, so ROS users can load it in their tools: a base link (the
/// camera at rest, OpenCV's optical axes: the world of this library), the pan joint, the
/// tilt joint, and the camera's optical frame, with the calibrated axes, origins and limits.
/// The chain base -> pan -> tilt -> camera reproduces world_T_camera(pan, tilt) =
/// A_pan(pan) A_tilt(tilt) with A(q) = T(p) R(n, q) T(-p):
///   pan joint:    origin p_pan, axis n_pan
///   tilt joint:   origin p_tilt - p_pan, axis n_tilt (the pan link is parallel to the base at 0)
///   camera joint: fixed, origin -p_tilt
#pragma once

#include <string>

#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::io {

std::string format_urdf(const PanTiltModel& model, const std::string& robot_name = "pantilt");

}  // namespace pantilt::io
