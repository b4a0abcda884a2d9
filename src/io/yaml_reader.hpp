// Reading YAML with errors that name the file, the line and the key: "calib.yaml:7: pan.rest_us:
// must be a number, got 'abc'". Shared by the readers of pantilt's YAML files.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt::io {

class YamlReader {
 public:
  explicit YamlReader(std::string source_name) : source_(std::move(source_name)) {}

  /// Parses the text; a syntax error becomes an InputError naming the line.
  YAML::Node load(const std::string& text) const;

  /// Checks the top-level `format` tag.
  void expect_format(const YAML::Node& root, const std::string& format) const;

  /// The child `key` of map `parent` (whose dotted name is `parent_name`, "" for the root),
  /// which must be a map / a finite number / ...; any other content throws.
  YAML::Node map(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  double number(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  double positive_number(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
  int positive_integer(const YAML::Node& parent, const std::string& parent_name, const std::string& key) const;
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

/// Emits that map, followed by `source` (when not empty) and the `extra` keys (name, value)
/// inside it.
void emit_camera(YAML::Emitter& out, const PinholeCamera& camera,
                 const std::vector<std::pair<std::string, double>>& extra, const std::string& source = "");

/// The whole content of a text file; FileError naming it when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);

}  // namespace pantilt::io
