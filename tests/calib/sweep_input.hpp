// Test helpers: the calibrator's input from a simulated sweep, and errors against the truth.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::calib {

/// The calibrator's input from a simulated sweep: the measured (noisy) 3D corners, or the
/// true ones.
inline Input input_from(const sim::Scenario& s, const std::vector<sim::FrameObservation>& frames, bool noisy = true) {
  Input input;
  input.board_cols = s.board.cols;
  input.board_rows = s.board.rows;
  input.square_m = s.board.square_m;
  input.pan_nominal = s.pan_nominal;
  input.tilt_nominal = s.tilt_nominal;
  input.camera = s.truth.camera;
  input.noise.kind = NoiseModel::Kind::rgbd;
  input.noise.pixel_sigma_px = std::max(s.sensor.pixel_sigma_px, 0.01);
  input.noise.fx_px = s.truth.camera.fx;
  for (const sim::FrameObservation& f : frames) {
    Frame frame;
    frame.frame = f.frame;
    frame.pan_us = f.pan_us;
    frame.tilt_us = f.tilt_us;
    for (const sim::CornerObservation& c : f.corners) {
      frame.corners.push_back({c.row, c.col, noisy ? c.camera_m : c.true_camera_m});
    }
    input.frames.push_back(frame);
  }
  return input;
}

inline double direction_error_deg(const RotationAxisd& a, const RotationAxisd& b) {
  return rad_to_deg(std::acos(std::min(1.0, a.direction().dot(b.direction()))));
}

inline double point_error_mm(const RotationAxisd& a, const RotationAxisd& b) { return (a.point() - b.point()).norm() * 1e3; }

inline sim::Scenario without_servo_errors(sim::Scenario s) {
  s.pan_behaviour = s.tilt_behaviour = {};
  return s;
}

}  // namespace pantilt::calib
