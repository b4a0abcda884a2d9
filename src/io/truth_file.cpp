// truth.yaml (truth_file.hpp): the calibration file's format for the true model, then the
// `truth:` section, written with yaml-cpp and read with the errors of every pantilt file.
#include "pantilt/io/truth_file.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "pantilt/core/error.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/number_format.hpp"
#include "yaml_reader.hpp"

namespace pantilt::io {
namespace {

std::string truth_section(const Truth& truth) {
  YAML::Emitter out;
  out << YAML::Comment("The synthetic rig's truth, beyond the calibration above: how its servos really move, "
                       "where the board is, and where each frame's servos settled.");
  out << YAML::BeginMap << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "preset" << YAML::Value << truth.preset;
  out << YAML::Key << "seed" << YAML::Value << truth.seed;
  const auto servo = [&](const char* name, const TrueServo& s) {
    out << YAML::Key << name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "nominal_gain_rad_per_us" << YAML::Value << shortest_decimal(s.nominal_gain_rad_per_us);
    out << YAML::Key << "backlash_us" << YAML::Value << shortest_decimal(s.backlash_us);
    out << YAML::Key << "deadband_us" << YAML::Value << shortest_decimal(s.deadband_us);
    out << YAML::Key << "jitter_us" << YAML::Value << shortest_decimal(s.jitter_us);
    out << YAML::EndMap;
  };
  servo("pan_servo", truth.pan_servo);
  servo("tilt_servo", truth.tilt_servo);
  // What the fast observation level of a later run on this rig (pt_eval --dataset) needs.
  if (truth.sensor) {
    out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "has_depth" << YAML::Value << truth.sensor->has_depth;
    out << YAML::Key << "pixel_sigma_px" << YAML::Value << shortest_decimal(truth.sensor->pixel_sigma_px);
    out << YAML::Key << "depth_noise" << YAML::Value << truth.sensor->depth_noise;
    out << YAML::Key << "integer_depth_lookup" << YAML::Value << truth.sensor->integer_depth_lookup;
    out << YAML::Key << "depth_noise_law" << YAML::Value << truth.sensor->depth_noise_law;
    out << YAML::EndMap;
  }
  out << YAML::Key << "world_T_board" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out << shortest_decimal(truth.world_T_board.linear()(r, c));
  }
  out << YAML::EndSeq;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) out << shortest_decimal(truth.world_T_board.translation()[r]);
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const TrueFrame& f : truth.frames) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "frame" << YAML::Value << f.frame << YAML::Key << "pan_rad"
        << YAML::Value << shortest_decimal(f.pan_rad) << YAML::Key << "tilt_rad" << YAML::Value
        << shortest_decimal(f.tilt_rad) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace

std::string format_truth(const Truth& truth) { return format_calibration({truth.model}) + truth_section(truth); }

Truth read_truth(const std::filesystem::path& path) {
  Truth truth;
  truth.model = read_calibration(path).model;
  const YamlReader reader(path.string());
  const YAML::Node root = reader.load(read_text_file(path));
  const YAML::Node section = reader.map(root, "", "truth");
  truth.preset = reader.string(section, "truth", "preset");
  const double seed = reader.number(section, "truth", "seed");
  if (seed < 0 || seed != std::floor(seed)) reader.fail(section["seed"], "truth.seed", "must be a whole number");
  truth.seed = std::uint64_t(seed);
  const auto servo = [&](const char* name, TrueServo& s) {
    const std::string key = std::string("truth.") + name;
    const YAML::Node node = reader.map(section, "truth", name);
    s.backlash_us = reader.number(node, key, "backlash_us");
    s.deadband_us = reader.number(node, key, "deadband_us");
    s.jitter_us = reader.number(node, key, "jitter_us");
    s.nominal_gain_rad_per_us = reader.positive_number(node, key, "nominal_gain_rad_per_us");
  };
  servo("pan_servo", truth.pan_servo);
  servo("tilt_servo", truth.tilt_servo);
  const YAML::Node pose = reader.map(section, "truth", "world_T_board");
  const std::vector<double> rotation = reader.numbers(pose, "truth.world_T_board", "rotation", 9);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) truth.world_T_board.linear()(r, c) = rotation[std::size_t(3 * r + c)];
  }
  truth.world_T_board.translation() = reader.vector3(pose, "truth.world_T_board", "translation_m");
  if (section["sensor"]) {  // older truth files: the preset's sensor
    const YAML::Node node = reader.map(section, "truth", "sensor");
    const auto flag = [&](const char* key) {
      try {
        return node[key].as<bool>();
      } catch (const YAML::Exception&) {
        reader.fail(node[key], std::string("truth.sensor.") + key, "must be true or false");
      }
    };
    TrueSensor sensor;
    sensor.has_depth = flag("has_depth");
    sensor.pixel_sigma_px = reader.number(node, "truth.sensor", "pixel_sigma_px");
    sensor.depth_noise = flag("depth_noise");
    sensor.integer_depth_lookup = flag("integer_depth_lookup");
    if (node["depth_noise_law"]) {
      sensor.depth_noise_law = reader.string(node, "truth.sensor", "depth_noise_law");
      const std::array<const char*, 4> laws{"kinect", "constant", "quadratic", "isotropic"};
      if (std::find(laws.begin(), laws.end(), sensor.depth_noise_law) == laws.end()) {
        reader.fail(node["depth_noise_law"], "truth.sensor.depth_noise_law", "must be kinect, constant, quadratic or isotropic");
      }
    }
    truth.sensor = sensor;
  }
  return truth;
}

}  // namespace pantilt::io
