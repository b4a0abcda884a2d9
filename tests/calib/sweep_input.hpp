// Test helpers: the calibrator's input from a simulated sweep, and errors against the truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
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

/// The input as a rig whose servos' channels are swapped records it: each frame's pan and tilt
/// pulses (and the pulses they came from) exchanged, and the nominal maps with them.
inline Input with_channels_swapped(Input input) {
  std::swap(input.rig.pan_servo, input.rig.tilt_servo);
  for (Frame& f : input.frames) {
    std::swap(f.pan_us, f.tilt_us);
    std::swap(f.pan_from_us, f.tilt_from_us);
  }
  return input;
}

inline sim::Scenario without_servo_errors(sim::Scenario s) {
  s.pan_behaviour = s.tilt_behaviour = {};
  return s;
}

}  // namespace pantilt::calib
