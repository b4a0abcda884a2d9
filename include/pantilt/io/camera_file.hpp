/// @file camera_file.hpp
/// Camera intrinsics from the files users already have, and to OpenCV's:
///  - OpenCV's `calibration` sample and cv::FileStorage (C++ or Python): a `%YAML:1.0` file
///    with `image_width`, `image_height`, and `camera_matrix` and `distortion_coefficients`
///    as `!!opencv-matrix {rows, cols, dt, data}`;
///  - ROS camera_info YAML (camera_calibration_parsers): `image_width`, `image_height`,
///    `camera_matrix: {rows, cols, data}`, `distortion_model` and `distortion_coefficients:
///    {rows, cols, data}`.
/// Both read into the OpenCV pinhole model of core/pinhole_camera.hpp: K without skew, and 4
/// or 5 distortion coefficients k1 k2 p1 p2 [k3] (more only when they are zero). Errors name
/// the file, the line and the field.
#pragma once

#include <filesystem>
#include <string>

#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt::io {

/// Throws InputError naming the field ("cam.yaml:7: camera_matrix.data: ..."), FileError when
/// the file cannot be read.
PinholeCamera read_camera_file(const std::filesystem::path& path);
PinholeCamera parse_camera_file(const std::string& yaml_text, const std::string& source_name);

/// The camera as cv::FileStorage writes it (`%YAML:1.0`, `!!opencv-matrix`), so OpenCV tools
/// and cv2.FileStorage read it; numbers in their shortest exact form.
std::string format_opencv_camera(const PinholeCamera& camera);
/// Written atomically.
void write_opencv_camera(const std::filesystem::path& path, const PinholeCamera& camera);

}  // namespace pantilt::io
