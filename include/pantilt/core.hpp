/// @file core.hpp
/// The kinematics core (Eigen only): axes, servo maps, camera, model, aiming.
#pragma once

#include "pantilt/core/aim.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/pinhole_camera.hpp"
#include "pantilt/core/rotation_axis.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/units.hpp"
