/// @file truth_file.hpp
/// truth.yaml, beside a synthetic dataset (pt_sim's, or a live session's with a sim: camera):
/// the true calibration, as a calibration file pt_aim reads, then a `truth:` section with what
/// no calibration holds: the preset and seed the rig was made from, each servo's behaviour
/// beyond its map, the sensor, the board's pose and each frame's true angles
/// (docs/dataset-format.md). render/truth.hpp turns it into the synthetic rig and back.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::io {

/// A servo's behaviour beyond its true map (sim::ServoBehaviour), and the gain the user believes.
struct TrueServo {
  double nominal_gain_rad_per_us = 0.0;
  double backlash_us = 0.0;
  double deadband_us = 0.0;
  double jitter_us = 0.0;
};

/// What a later run on the same rig needs of its sensor (sim::SensorModel's part of it).
struct TrueSensor {
  bool has_depth = true;
  double pixel_sigma_px = 0.1;
  bool depth_noise = true;
  bool integer_depth_lookup = false;
  /// sim::DepthNoise's name (kinect, constant, quadratic, isotropic); kinect in older files.
  std::string depth_noise_law = "kinect";
};

/// Where one frame's servos really settled.
struct TrueFrame {
  int frame = 0;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};

struct Truth {
  PanTiltModel model;  ///< the true axes, maps (with backlash) and camera
  std::string preset;
  std::uint64_t seed = 0;
  TrueServo pan_servo;
  TrueServo tilt_servo;
  std::optional<TrueSensor> sensor;  ///< empty in files older than the sensor section
  Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();
  std::vector<TrueFrame> frames;  ///< written; not read back (no later run needs them)
};

std::string format_truth(const Truth& truth);

/// Throws InputError naming the file, line and key; FileError when it cannot be read.
Truth read_truth(const std::filesystem::path& path);

}  // namespace pantilt::io
