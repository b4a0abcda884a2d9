// Reads and writes the dataset directory (docs/dataset-format.md): rig.yaml with yaml-cpp,
// frames.csv and corners.csv through the CSV reader (csv_reader.hpp), and each image's header
// checked against rig.yaml's camera (image_info.hpp).
#include "pantilt/io/dataset.hpp"

#include <cstdio>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/io/number_format.hpp"
#include "csv_reader.hpp"
#include "yaml_reader.hpp"

namespace pantilt::io {
namespace {

void check_image(const std::filesystem::path& directory, const std::string& relative, const DatasetRig& rig,
                 bool depth, const std::string& where) {
  const std::filesystem::path path = directory / relative;
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::is_regular_file(status)) {
    const std::string what = !std::filesystem::exists(status)       ? "does not exist"
                             : std::filesystem::is_directory(status) ? "is a directory, not an image"
                                                                     : "is not a regular file (a device or a pipe), not an image";
    throw InputError(where + ": " + (depth ? "depth" : "color") + ": " + path.string() + " " + what);
  }
  const ImageInfo info = read_image_info(path);
  const std::string format = info.format;
  if (depth && format != "PNG" && format != "TIFF") {
    throw InputError(path.string() + ": a " + format +
                     " file; a depth image must be a 16-bit single-channel PNG or TIFF (lossless; named at " + where + ")");
  }
  if (info.width != rig.camera.width || info.height != rig.camera.height) {
    std::ostringstream message;
    message << path.string() << ": " << info.width << " x " << info.height << " pixels; rig.yaml's camera is "
            << rig.camera.width << " x " << rig.camera.height << " (named at " << where << ")";
    throw InputError(message.str());
  }
  if (depth && (info.bit_depth != 16 || info.channels != 1)) {
    std::ostringstream message;
    message << path.string() << ": a " << info.bit_depth << "-bit " << info.channels << "-channel " << format
            << "; a depth image must be 16-bit single-channel (named at " << where << ")";
    throw InputError(message.str());
  }
  if (!depth && info.bit_depth != 8) {
    std::ostringstream message;
    message << path.string() << ": a " << info.bit_depth << "-bit " << info.format << "; a colour image must be 8-bit (named at "
            << where << ")";
    throw InputError(message.str());
  }
}

}  // namespace

PinholeCamera nominal_camera(int width, int height) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = double(width);
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  return camera;
}

DatasetRig parse_rig(const std::string& yaml_text, const std::string& source_name) {
  const YamlReader reader(source_name);
  const YAML::Node root = reader.load(yaml_text);
  reader.expect_format(root, kDatasetFormat);
  DatasetRig rig;
  const YAML::Node camera = reader.map(root, "", "camera");
  rig.intrinsics_given = camera["fx"] || camera["fy"] || camera["cx"] || camera["cy"] || camera["distortion"];
  if (rig.intrinsics_given) {
    rig.camera = read_camera(reader, root, "camera", /*distortion_optional=*/true);
  } else {
    rig.camera = nominal_camera(reader.positive_integer(camera, "camera", "width", kImageSideMax_px),
                                reader.positive_integer(camera, "camera", "height", kImageSideMax_px));
  }
  // Only depth images need it: an RGB camera's rig.yaml may leave it out (then millimetres).
  if (camera["depth_scale_m"]) rig.depth_scale_m = reader.positive_number(camera, "camera", "depth_scale_m");
  const YAML::Node board = reader.map(root, "", "board");
  const auto corners = [&](const char* key) {
    const int count = reader.positive_integer(board, "board", key, 1000);
    if (count < 3) {
      reader.fail(board[key], std::string("board.") + key,
                  std::to_string(count) + " inner corners: too small to be a board (at least 3 along each side)");
    }
    return count;
  };
  rig.board.cols = corners("cols");
  rig.board.rows = corners("rows");
  rig.board.square_m = reader.number_within(board, "board", "square_m", 1e-4, 10.0, "m: a square of 0.1 mm to 10 m");
  const YAML::Node servo = reader.map(root, "", "servo");
  // The limits the board enforces, when known (a live session records its board's): the
  // calibration's limits, so that aiming never plans a pulse the board refuses.
  const auto nominal = [&](const std::string& joint) {
    const std::string rest_key = joint + "_rest_us";
    const double rest_us = reader.number(servo, "servo", rest_key);
    if (!(rest_us >= kHobbyMin_us && rest_us <= kHobbyMax_us)) {
      reader.fail(servo[rest_key], "servo." + rest_key,
                  shortest_decimal(rest_us) + " us is outside the hobby servo range 500..2500 us");
    }
    // The gain in SI, or in the datasheet's deg/us (converted here, recorded in rad/us).
    const std::string rad_key = joint + "_gain_rad_per_us";
    const std::string deg_key = joint + "_gain_deg_per_us";
    if (servo[rad_key] && servo[deg_key]) {
      reader.fail(servo[deg_key], "servo." + deg_key, "and servo." + rad_key + " both given: give the gain once");
    }
    const double gain = servo[deg_key] ? deg_to_rad(reader.number_within(servo, "servo", deg_key, rad_to_deg(1e-6),
                                                                          rad_to_deg(kGainMax_rad_per_us),
                                                                          "deg/us: a hobby servo turns about 0.09 deg per us"))
                                       : reader.number_within(servo, "servo", rad_key, 1e-6, kGainMax_rad_per_us, kGainRange);
    double limit_us[2] = {kHobbyMin_us, kHobbyMax_us};
    const char* ends[2] = {"_min_us", "_max_us"};
    for (int end = 0; end < 2; ++end) {
      const std::string key = joint + ends[end];
      if (servo[key]) {
        limit_us[end] = reader.number_within(servo, "servo", key, kHobbyMin_us, kHobbyMax_us, "us: the firmware's bounds");
      }
    }
    if (!(limit_us[0] <= rest_us && rest_us <= limit_us[1] && limit_us[0] < limit_us[1])) {
      reader.fail(servo[joint + "_min_us"] ? servo[joint + "_min_us"] : servo[rest_key], "servo." + joint + "_min_us",
                  "the limits " + shortest_decimal(limit_us[0]) + ".." + shortest_decimal(limit_us[1]) +
                      " us must hold the rest pulse " + shortest_decimal(rest_us) + " us inside them");
    }
    return ServoMap(rest_us, gain, limit_us[0], limit_us[1]);
  };
  rig.pan_servo = nominal("pan");
  rig.tilt_servo = nominal("tilt");
  return rig;
}

std::vector<DatasetFrame> parse_frames(const std::string& csv_text, const std::string& source_name) {
  const CsvReader csv(csv_text, source_name, kFramesHeader, kFramesStationHeader);
  std::vector<DatasetFrame> frames;
  std::map<int, int> line_of_frame;
  for (const CsvReader::Row& row : csv.rows()) {
    DatasetFrame frame;
    frame.frame = csv.whole_number(row, 0, 0);
    if (const auto [at, inserted] = line_of_frame.emplace(frame.frame, row.line); !inserted) {
      csv.fail(row, 0, "frame " + std::to_string(frame.frame) + " appears twice (also on line " +
                           std::to_string(at->second) + ")");
    }
    frame.pan_us = csv.pulse(row, 1);
    frame.tilt_us = csv.pulse(row, 2);
    frame.color = csv.relative_path(row, 3);
    frame.depth = csv.relative_path(row, 4);
    if (frame.color.empty() && !frame.depth.empty()) csv.fail(row, 3, "empty, but the frame has a depth image");
    if (csv.fields() > 5) frame.station = csv.whole_number(row, 5, 0);
    frames.push_back(frame);
  }
  if (frames.empty()) throw InputError(source_name + ": no frames (only the header)");
  // Capture order is the frame column's, whatever the rows' order: a servo's backlash is read
  // from the pulse it was commanded before.
  std::stable_sort(frames.begin(), frames.end(), [](const DatasetFrame& a, const DatasetFrame& b) { return a.frame < b.frame; });
  return frames;
}

std::vector<DatasetCorner> parse_corners(const std::string& csv_text, const std::string& source_name,
                                         const DatasetRig& rig, const std::vector<DatasetFrame>& frames) {
  const CsvReader csv(csv_text, source_name, kCornersHeader);
  std::set<int> known_frames;
  for (const DatasetFrame& frame : frames) known_frames.insert(frame.frame);
  std::map<std::array<int, 3>, int> line_of_corner;
  std::vector<DatasetCorner> corners;
  for (const CsvReader::Row& row : csv.rows()) {
    DatasetCorner corner;
    corner.frame = csv.whole_number(row, 0, 0);
    if (known_frames.count(corner.frame) == 0) {
      csv.fail(row, 0, "frame " + std::to_string(corner.frame) + " is not in frames.csv");
    }
    corner.row = csv.whole_number(row, 1, 0);
    if (corner.row >= rig.board.rows) {
      csv.fail(row, 1, std::to_string(corner.row) + " is outside the board's rows 0.." + std::to_string(rig.board.rows - 1));
    }
    corner.col = csv.whole_number(row, 2, 0);
    if (corner.col >= rig.board.cols) {
      csv.fail(row, 2, std::to_string(corner.col) + " is outside the board's cols 0.." + std::to_string(rig.board.cols - 1));
    }
    corner.camera_m = Eigen::Vector3d(csv.number(row, 3), csv.number(row, 4), csv.number(row, 5));
    if (!(corner.camera_m.z() > 0.0)) csv.fail(row, 5, "must be positive: a corner the camera sees is in front of it");
    if (const auto [at, inserted] = line_of_corner.emplace(std::array<int, 3>{corner.frame, corner.row, corner.col}, row.line);
        !inserted) {
      csv.fail(row, 0, "corner (" + std::to_string(corner.row) + ", " + std::to_string(corner.col) + ") of frame " +
                           std::to_string(corner.frame) + " appears twice (also on line " + std::to_string(at->second) + ")");
    }
    corners.push_back(corner);
  }
  return corners;
}

DatasetRig read_rig(const std::filesystem::path& path) { return parse_rig(read_text_file(path), path.string()); }

std::string frame_image_name(const std::string& folder, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%03d.png", frame);
  return folder + name;
}

Dataset read_dataset(const std::filesystem::path& directory, const DatasetReadOptions& options) {
  if (!std::filesystem::is_directory(directory)) {
    throw FileError(directory.string() + ": not a dataset directory (it does not exist or is not a directory)");
  }
  Dataset dataset;
  dataset.directory = directory;
  const std::filesystem::path rig_path = directory / "rig.yaml";
  const std::filesystem::path frames_path = directory / "frames.csv";
  const std::filesystem::path corners_path = directory / "corners.csv";
  dataset.rig = parse_rig(read_text_file(rig_path), rig_path.string());
  dataset.frames = parse_frames(read_text_file(frames_path, kCsvFileMaxBytes), frames_path.string());
  dataset.has_corners = std::filesystem::exists(corners_path);
  if (dataset.has_corners) {
    dataset.corners =
        parse_corners(read_text_file(corners_path, kCsvFileMaxBytes), corners_path.string(), dataset.rig, dataset.frames);
  }
  for (std::size_t i = 0; i < dataset.frames.size(); ++i) {
    const DatasetFrame& frame = dataset.frames[i];
    const std::string where = frames_path.string() + ":" + std::to_string(i + 2);
    if (frame.color.empty() && !dataset.has_corners) {
      throw InputError(where + ": color: empty, and there is no corners.csv: the frame has nothing to calibrate from");
    }
    if (options.check_images && !frame.color.empty()) check_image(directory, frame.color, dataset.rig, false, where);
    if (options.check_images && !frame.depth.empty()) check_image(directory, frame.depth, dataset.rig, true, where);
  }
  dataset.rest_frame = split_sweeps(dataset.frames, dataset.rig.pan_servo.rest_us(), dataset.rig.tilt_servo.rest_us()).rest;
  if (dataset.rest_frame >= 0 && dataset.frames[std::size_t(dataset.rest_frame)].station != 0) {
    throw InputError(frames_path.string() + ":" + std::to_string(dataset.rest_frame + 2) + ": station: the rest frame (frame " +
                     std::to_string(dataset.frames[std::size_t(dataset.rest_frame)].frame) + ") is at station " +
                     std::to_string(dataset.frames[std::size_t(dataset.rest_frame)].station) +
                     "; the rest frame defines the world and its board is station 0");
  }
  if (dataset.rest_frame < 0 && options.require_rest_frame) {
    std::ostringstream message;
    message << frames_path.string() << ": no frame has the rest pulses (pan " << dataset.rig.pan_servo.rest_us()
            << " us, tilt " << dataset.rig.tilt_servo.rest_us()
            << " us, from rig.yaml); the rest pose defines the world frame, so a dataset needs one";
    throw InputError(message.str());
  }
  return dataset;
}

std::string format_rig(const DatasetRig& rig) {
  YAML::Emitter out;
  out << YAML::Comment("pantilt dataset: camera intrinsics (OpenCV model), the checkerboard, the nominal servo maps");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kDatasetFormat;
  out << YAML::Key << "camera" << YAML::Value;
  if (rig.intrinsics_given) {
    emit_camera(out, rig.camera, {{"depth_scale_m", rig.depth_scale_m}});
  } else {
    out << YAML::BeginMap << YAML::Key << "width" << YAML::Value << rig.camera.width << YAML::Key << "height"
        << YAML::Value << rig.camera.height << YAML::Key << "depth_scale_m" << YAML::Value
        << shortest_decimal(rig.depth_scale_m) << YAML::EndMap;
  }
  out << YAML::Key << "board" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cols" << YAML::Value << rig.board.cols;
  out << YAML::Key << "rows" << YAML::Value << rig.board.rows;
  out << YAML::Key << "square_m" << YAML::Value << shortest_decimal(rig.board.square_m);
  out << YAML::EndMap;
  out << YAML::Key << "servo" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "pan_rest_us" << YAML::Value << shortest_decimal(rig.pan_servo.rest_us());
  out << YAML::Key << "tilt_rest_us" << YAML::Value << shortest_decimal(rig.tilt_servo.rest_us());
  out << YAML::Key << "pan_gain_rad_per_us" << YAML::Value << shortest_decimal(rig.pan_servo.gain_rad_per_us());
  out << YAML::Key << "tilt_gain_rad_per_us" << YAML::Value << shortest_decimal(rig.tilt_servo.gain_rad_per_us());
  for (const auto& [joint, map] : {std::pair{"pan", &rig.pan_servo}, std::pair{"tilt", &rig.tilt_servo}}) {
    if (map->min_us() == kHobbyMin_us && map->max_us() == kHobbyMax_us) continue;  // the default: as files were
    out << YAML::Key << std::string(joint) + "_min_us" << YAML::Value << shortest_decimal(map->min_us());
    out << YAML::Key << std::string(joint) + "_max_us" << YAML::Value << shortest_decimal(map->max_us());
  }
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string format_frames(const std::vector<DatasetFrame>& frames) {
  // The station column only when the board moved: one-station datasets stay as they were.
  const bool stations = std::any_of(frames.begin(), frames.end(), [](const DatasetFrame& f) { return f.station != 0; });
  std::string text = std::string(stations ? kFramesStationHeader : kFramesHeader) + "\n";
  for (const DatasetFrame& f : frames) {
    if (f.color.find(',') != std::string::npos || f.depth.find(',') != std::string::npos) {
      throw InputError("frames.csv: image paths must not contain commas ('" + f.color + "', '" + f.depth + "')");
    }
    text += std::to_string(f.frame) + "," + shortest_decimal(f.pan_us) + "," + shortest_decimal(f.tilt_us) + "," +
            f.color + "," + f.depth + (stations ? "," + std::to_string(f.station) : "") + "\n";
  }
  return text;
}

std::string format_corners(const std::vector<DatasetCorner>& corners) {
  std::string text = std::string(kCornersHeader) + "\n";
  for (const DatasetCorner& c : corners) {
    text += std::to_string(c.frame) + "," + std::to_string(c.row) + "," + std::to_string(c.col) + "," +
            shortest_decimal(c.camera_m.x()) + "," + shortest_decimal(c.camera_m.y()) + "," +
            shortest_decimal(c.camera_m.z()) + "\n";
  }
  return text;
}

}  // namespace pantilt::io
