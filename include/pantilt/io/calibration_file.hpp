/// @file calibration_file.hpp
/// The calibration file (`format: pantilt-calibration/1`, YAML; see docs/calibration-file.md):
/// the camera intrinsics and, per joint, the axis direction and point, the servo map and its
/// limits. Reading validates every key and names file, line and key in its errors; writing is
/// atomic (a temporary file renamed over the target), so a failure never leaves half a file.
#pragma once

#include <filesystem>
#include <string>

#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::io {

inline constexpr const char* kCalibrationFormat = "pantilt-calibration/1";

/// What a calibration file holds. Later fields (uncertainties, fit statistics) join here.
struct Calibration {
  PanTiltModeld model;
};

/// Throws FileError when the file cannot be read, InputError when its content is not a valid
/// calibration ("calib.yaml:7: pan.gain_rad_per_us: must be positive ...").
Calibration read_calibration(const std::filesystem::path& path);

/// Parses calibration YAML text; `source_name` stands for the file in messages.
Calibration parse_calibration(const std::string& yaml_text, const std::string& source_name);

/// The YAML text of a calibration (doubles written so they read back exactly).
std::string format_calibration(const Calibration& calibration);

/// Writes atomically; throws FileError on failure, leaving any earlier file untouched.
void write_calibration(const std::filesystem::path& path, const Calibration& calibration);

}  // namespace pantilt::io
