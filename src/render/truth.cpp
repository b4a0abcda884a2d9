// The synthetic rig to and from truth.yaml (truth.hpp): the scenario's parts that the file
// format (io/truth_file.hpp) holds.
#include "pantilt/render/truth.hpp"

#include "pantilt/core/error.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/truth_file.hpp"

namespace pantilt::render {

// The synthetic rig this module renders and writes.
using namespace pantilt::sim;


std::string format_truth(const Scenario& s, const std::vector<FrameObservation>& frames) {
  io::Truth truth;
  truth.model = true_calibration(s);
  truth.preset = s.name;
  truth.seed = s.seed;
  const auto servo = [](const ServoBehaviour& b, const ServoMap& nominal) {
    return io::TrueServo{nominal.gain_rad_per_us(), b.backlash_us, b.deadband_us, b.jitter_us};
  };
  truth.pan_servo = servo(s.pan_behaviour, s.pan_nominal);
  truth.tilt_servo = servo(s.tilt_behaviour, s.tilt_nominal);
  truth.sensor = io::TrueSensor{s.sensor.has_depth, s.sensor.pixel_sigma_px, s.sensor.depth_noise,
                                s.sensor.integer_depth_lookup, to_string(s.sensor.depth_noise_law)};
  truth.world_T_board = s.world_T_board;
  for (const FrameObservation& f : frames) truth.frames.push_back({f.frame, f.true_angles.pan_rad, f.true_angles.tilt_rad});
  return io::format_truth(truth);
}

Scenario read_truth(const std::filesystem::path& dataset) {
  const std::filesystem::path path = dataset / "truth.yaml";
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string() + ": no such file; only synthetic datasets (pt_sim, a sim: camera) carry their truth");
  }
  const io::DatasetRig rig = io::read_rig(dataset / "rig.yaml");
  const io::Truth truth = io::read_truth(path);
  Scenario s = scenario_by_name(truth.preset, truth.seed);
  s.truth = truth.model;
  const auto servo = [](const io::TrueServo& t, ServoBehaviour& behaviour, ServoMap& nominal, const ServoMap& true_map,
                        double rest_us) {
    behaviour = {t.backlash_us, t.deadband_us, t.jitter_us};
    nominal = ServoMap(rest_us, t.nominal_gain_rad_per_us, true_map.min_us(), true_map.max_us());
  };
  servo(truth.pan_servo, s.pan_behaviour, s.pan_nominal, truth.model.pan_servo, rig.pan_servo.rest_us());
  servo(truth.tilt_servo, s.tilt_behaviour, s.tilt_nominal, truth.model.tilt_servo, rig.tilt_servo.rest_us());
  s.world_T_board = truth.world_T_board;
  if (truth.sensor) {  // older truth files: the preset's sensor
    s.sensor.has_depth = truth.sensor->has_depth;
    s.sensor.pixel_sigma_px = truth.sensor->pixel_sigma_px;
    s.sensor.depth_noise = truth.sensor->depth_noise;
    s.sensor.integer_depth_lookup = truth.sensor->integer_depth_lookup;
    s.sensor.depth_noise_law = depth_noise_from_string(truth.sensor->depth_noise_law);  // read_truth checked it
  }
  s.sensor.depth_scale_m = rig.depth_scale_m;
  s.board = rig.board;
  return s;
}

}  // namespace pantilt::render
