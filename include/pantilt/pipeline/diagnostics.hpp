/// @file diagnostics.hpp
/// What the library found, said in the terms of the interface its user meets: pt_calibrate's
/// options, or the Python module's keyword arguments. calib and vision report findings as data
/// (calib::Diagnostic, vision::CornerSetupError) and name no option; this is where the options'
/// names live, once for both interfaces.
#pragma once

#include <string>
#include <vector>

#include "pantilt/calib/result.hpp"

namespace pantilt::pipeline {

/// Who the user talks to: pt_calibrate's command line, or `import pantilt`.
enum class Interface { command_line, python };

/// An option pt_calibrate and the Python module share (DatasetChoices' fields, and
/// pt_calibrate's --camera-file / camera_file=).
enum class Option { method, intrinsics, servo_maps, noise, pixel_sigma, sigma_mm, mode, corners_only, camera_file, threads, strict };

/// The option's name: "--intrinsics" on the command line, "intrinsics" in Python.
std::string option_name(Option option, Interface interface);
/// The option set to `value`: "--intrinsics refine" or "intrinsics='refine'"; a number is
/// written as given ("--pixel-sigma 0.1", "pixel_sigma_px=0.1"); a flag (corners_only) takes
/// no value ("--corners-only", "corners_only=True"; "--strict", "strict=True").
std::string option_set(Option option, const std::string& value, Interface interface);

/// A calibration's diagnostic: calib::describe()'s finding and what to do about it, in the
/// interface's terms.
std::string phrase(const calib::Diagnostic& diagnostic, Interface interface);
/// Each of the result's diagnostics phrased, in order.
std::vector<std::string> warnings(const calib::Result& result, Interface interface);

}  // namespace pantilt::pipeline
