/// @file calibration_input.hpp
/// The calibrator's input from a simulated sweep, for tests and benchmarks: the measured
/// (noisy) 3D corners, or the true ones, with the scenario's nominal servos and an RGB-D noise
/// model matching its sensor. Header-only; needs pantilt::sim and pantilt::calib.
#pragma once

#include <algorithm>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim {

/// The calibrator's input without its frames: the scenario's board, nominal servos and camera,
/// and the RGB-D noise model of its sensor.
inline calib::Input calibration_rig(const Scenario& s) {
  calib::Input input;
  input.rig = nominal_rig(s);
  input.noise.kind = calib::NoiseModel::Kind::rgbd;
  input.noise.pixel_sigma_px = std::max(s.sensor.pixel_sigma_px, 0.01);  // > 0: a noise-free sweep still whitens
  input.noise.fx_px = s.truth.camera.fx;
  return input;
}

inline calib::Input calibration_input(const Scenario& s, const std::vector<FrameObservation>& frames,
                                      bool measured = true) {
  calib::Input input = calibration_rig(s);
  for (const FrameObservation& f : frames) {
    // Every frame of the sweep is kept, so each servo arrives from the frame before.
    calib::Frame frame{f.frame, f.pan_us, f.tilt_us, {}, std::nullopt, std::nullopt};
    for (const CornerObservation& c : f.corners) {
      frame.corners.push_back({c.row, c.col, measured ? c.camera_m : c.true_camera_m});
    }
    input.frames.push_back(frame);
  }
  return input;
}

}  // namespace pantilt::sim
