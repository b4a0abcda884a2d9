// Test helpers: the calibrator's input from a simulated sweep, and errors against the truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::calib {

/// The calibrator's input from a simulated sweep: the measured (noisy) 3D corners, or the
/// true ones.
inline Input input_from(const sim::Scenario& s, const std::vector<sim::FrameObservation>& frames, bool noisy = true) {
  return pipeline::input_from_sweep(s, frames, noisy ? pipeline::SweepCorners::measured : pipeline::SweepCorners::truth);
}

inline double direction_error_deg(const RotationAxis& a, const RotationAxis& b) {
  return rad_to_deg(direction_difference_rad(a, b));
}

inline double point_error_mm(const RotationAxis& a, const RotationAxis& b) { return point_distance_m(a, b) * 1e3; }

inline sim::Scenario without_servo_errors(sim::Scenario s) {
  s.pan_behaviour = s.tilt_behaviour = {};
  return s;
}

}  // namespace pantilt::calib
