// read_truth(): the synthetic rig behind a dataset's truth.yaml (see render.hpp).
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "io/yaml_reader.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/sim/render.hpp"

namespace pantilt::sim {

Scenario read_truth(const std::filesystem::path& dataset) {
  const std::filesystem::path path = dataset / "truth.yaml";
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string() + ": no such file; only synthetic datasets (pt_sim, a sim: camera) carry their truth");
  }
  const io::DatasetRig rig = io::read_rig(dataset / "rig.yaml");
  const PanTiltModel truth = io::read_calibration(path).model;
  const io::YamlReader reader(path.string());
  const YAML::Node root = reader.load(io::read_text_file(path));
  const YAML::Node section = reader.map(root, "", "truth");
  const std::string preset = reader.string(section, "truth", "preset");
  const double seed = reader.number(section, "truth", "seed");
  if (seed < 0 || seed != std::floor(seed)) reader.fail(section["seed"], "truth.seed", "must be a whole number");
  Scenario s = scenario_by_name(preset, std::uint64_t(seed));
  s.truth = truth;
  const auto servo = [&](const char* name, ServoBehaviour& behaviour, ServoMap& nominal, const ServoMap& true_map,
                         double rest_us) {
    const std::string key = std::string("truth.") + name;
    const YAML::Node node = reader.map(section, "truth", name);
    behaviour.backlash_us = reader.number(node, key, "backlash_us");
    behaviour.deadband_us = reader.number(node, key, "deadband_us");
    behaviour.jitter_us = reader.number(node, key, "jitter_us");
    nominal = ServoMap(rest_us, reader.positive_number(node, key, "nominal_gain_rad_per_us"), true_map.min_us(),
                        true_map.max_us());
  };
  servo("pan_servo", s.pan_behaviour, s.pan_nominal, truth.pan_servo, rig.pan_servo.rest_us());
  servo("tilt_servo", s.tilt_behaviour, s.tilt_nominal, truth.tilt_servo, rig.tilt_servo.rest_us());
  const YAML::Node pose = reader.map(section, "truth", "world_T_board");
  const std::vector<double> rotation = reader.numbers(pose, "truth.world_T_board", "rotation", 9);
  s.world_T_board = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) s.world_T_board.linear()(r, c) = rotation[std::size_t(3 * r + c)];
  }
  s.world_T_board.translation() = reader.vector3(pose, "truth.world_T_board", "translation_m");
  if (section["sensor"]) {  // older truth files: the preset's sensor
    const YAML::Node sensor = reader.map(section, "truth", "sensor");
    const auto flag = [&](const char* key) {
      try {
        return sensor[key].as<bool>();
      } catch (const YAML::Exception&) {
        reader.fail(sensor[key], std::string("truth.sensor.") + key, "must be true or false");
      }
    };
    s.sensor.has_depth = flag("has_depth");
    s.sensor.pixel_sigma_px = reader.number(sensor, "truth.sensor", "pixel_sigma_px");
    s.sensor.depth_noise = flag("depth_noise");
    s.sensor.integer_depth_lookup = flag("integer_depth_lookup");
  }
  s.sensor.depth_scale_m = rig.depth_scale_m;
  s.board = rig.board;
  return s;
}

}  // namespace pantilt::sim
