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
  return rad_to_deg(std::acos(std::min(1.0, a.direction().dot(b.direction()))));
}

inline double point_error_mm(const RotationAxis& a, const RotationAxis& b) { return (a.point() - b.point()).norm() * 1e3; }

inline sim::Scenario without_servo_errors(sim::Scenario s) {
  s.pan_behaviour = s.tilt_behaviour = {};
  return s;
}

/// The scenario with straight true servo maps (their gain at rest), for the methods that fit
/// lines and for sweeps too short to carry a curve's terms.
inline sim::Scenario with_straight_servos(sim::Scenario s) {
  for (ServoMap* map : {&s.truth.pan_servo, &s.truth.tilt_servo}) {
    *map = ServoMap(map->rest_us(), map->gain_rad_per_us(), map->min_us(), map->max_us(), map->backlash_us());
  }
  return s;
}

}  // namespace pantilt::calib
