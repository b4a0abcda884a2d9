/// @file calibration_summary.hpp
/// The calibration as a person reads it in a terminal: the fit's statistics, then per joint
/// the axis (its angle from the camera's x or y axis, where it passes the optical centre), the
/// servo's gain against the nominal and its backlash, each with its 1-sigma.
#pragma once

#include <string>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::report {

/// Lines ending in '\n'; the nominal servo maps come from `input`.
std::string format_summary(const calib::Result& result, const calib::Input& input);

}  // namespace pantilt::report
