// Reading YAML with errors that name the file, the line and the key: "calib.yaml:7: pan.rest_us:
// must be a number, got 'abc'". Shared by the readers of pantilt's YAML files.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt::io {

class YamlReader {
 public:
  explicit YamlReader(std::string source_name) : source_(std::move(source_name)) {}

  /// Parses the text; a syntax error becomes an InputError naming the line, and so does a key
  /// that appears twice in one map (naming both lines: YAML would quietly take the first).
  YAML::Node load(const std::string& text) const;

  /// Checks the top-level `format` tag.
  void expect_format(const YAML::Node& root, const std::string& format) const;

  /// The child `key` of map `parent` (whose dotted name is `parent_name`, "" for the root),
  /// which must be a map / a finite number / ...; any other content throws.
  YAML::Node map(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  double number(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  double positive_number(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  /// A number within [low, high]: values no rig can have (a gain of 1e308, limits of
  /// -100000 us) are refused, the message saying the range and `why` it is the range.
  double number_within(const YAML::Node& parent, const std::string& parent_name, const std::string& key, double low,
                       double high, const std::string& why) const;
  /// A whole number from 1 to `most` (a million unless said).
  int positive_integer(const YAML::Node& parent, const std::string& parent_name, const std::string& key,
                       int most = 1000000) const;
  std::string string(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  std::vector<double> numbers(const YAML::Node& parent, const std::string& parent_name,
                              const std::string& key, std::size_t count) const;
  Eigen::Vector3d vector3(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;

  /// Throws InputError "<source>:<line of node>: <key>: <what>".
  [[noreturn]] void fail(const YAML::Node& node, const std::string& key, const std::string& what) const;

 private:
  YAML::Node child(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  double to_number(const YAML::Node& node, const std::string& key) const;

  std::string source_;
};

/// The camera map (width, height, fx, fy, cx, cy, distortion) under `key` of the root; with
/// `distortion_optional`, a missing distortion is zero.
PinholeCamera read_camera(const YamlReader& reader, const YAML::Node& root, const std::string& key = "camera",
                          bool distortion_optional = false);

/// Emits that map, followed by `source` (when not empty), the `extra` keys (name, value) and
/// the `sequences` (name, numbers: a flow sequence each) inside it.
void emit_camera(YAML::Emitter& out, const PinholeCamera& camera,
                 const std::vector<std::pair<std::string, double>>& extra, const std::string& source = "",
                 const std::vector<std::pair<std::string, std::vector<double>>>& sequences = {});

/// The largest image side a camera may declare (px): 2.8x a 50-megapixel sensor's 8688 px, so
/// that a mistyped size is refused before a gigabyte-sized image is decoded.
inline constexpr int kImageSideMax_px = 16384;

/// The largest servo gain a file may hold: 0.01 rad/us (0.57 deg/us) is six times a hobby
/// servo's (0.09 deg/us), and kGainRange says so in messages.
inline constexpr double kGainMax_rad_per_us = 0.01;
inline constexpr const char* kGainRange = "rad/us: a hobby servo turns about 0.0016 rad (0.09 deg) per us";
/// Pulses a file may hold (us): the firmware takes 500..2500; a calibration extrapolates a map
/// somewhat beyond.
inline constexpr double kPulseLowest_us = 0.0;
inline constexpr double kPulseHighest_us = 5000.0;

/// The largest YAML file pantilt reads (a calibration file or rig.yaml is a few kB).
inline constexpr std::uintmax_t kYamlFileMaxBytes = 1u << 20;
/// The largest CSV file (corners.csv: about 50 bytes a corner).
inline constexpr std::uintmax_t kCsvFileMaxBytes = std::uintmax_t(1) << 30;

/// The whole content of a text file; FileError naming it when it cannot be read, is not a
/// regular file (a device such as /dev/zero, a pipe, a directory) or is over `max_bytes`.
std::string read_text_file(const std::filesystem::path& path, std::uintmax_t max_bytes = kYamlFileMaxBytes);

}  // namespace pantilt::io
