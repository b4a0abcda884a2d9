// pt_sim: writes a synthetic dataset (rig.yaml, frames.csv, corners.csv, truth.yaml, images).
#include "pt_sim/sim_command.hpp"

#include <unistd.h>

#include <cmath>
#include <ostream>
#include <utility>

#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::apps {
namespace {

void check(bool ok, const std::string& what) {
  if (!ok) throw InputError(what);
}

void apply_overrides(const SimCommand& c, sim::Scenario& s) {
  if (c.noise_free) {
    s.sensor.pixel_sigma_px = 0.0;
    s.sensor.depth_noise = false;
    s.sensor.holes_per_frame = 0;
    s.sensor.dark_square_dropout = 0.0;
    s.sensor.flying_pixels = false;
    s.sensor.lateral_sigma_px = 0.0;
    s.sensor.image_noise_sigma = 0.0;
    s.pan_behaviour = s.tilt_behaviour = {};
  }
  if (c.pan_frames) {
    check(*c.pan_frames >= 2 && *c.pan_frames <= 10000, "--pan-frames must be 2..10000");
    s.pan_frames = *c.pan_frames;
  }
  if (c.tilt_frames) {
    check(*c.tilt_frames >= 2 && *c.tilt_frames <= 10000, "--tilt-frames must be 2..10000");
    s.tilt_frames = *c.tilt_frames;
  }
  if (c.stations) {
    check(*c.stations >= 1 && *c.stations <= 9, "--stations must be 1..9");
    s.stations = *c.stations;
  }
  if (c.tilt_stations) {
    check(*c.tilt_stations >= 0 && *c.tilt_stations <= 8, "--tilt-stations must be 0..8");
    s.tilt_stations = *c.tilt_stations;
  }
  if (c.placements) {
    s.placements.clear();
    std::size_t begin = 0;
    while (begin <= c.placements->size()) {
      const std::size_t end = std::min(c.placements->find(',', begin), c.placements->size());
      const std::string field = c.placements->substr(begin, end - begin);
      const std::size_t colon = field.find(':');
      const std::string form = "--placements '" + *c.placements + "': '" + field +
                               "' must be DISTANCE_FACTOR:TURN_DEG, two numbers (e.g. 0.6:0 or 1:45)";
      check(colon != std::string::npos && field.find(':', colon + 1) == std::string::npos, form);
      std::string pair = field;
      pair[colon] = ',';
      const std::vector<double> values = parse_numbers(pair, 2, "--placements");
      check(values[0] >= 0.2 && values[0] <= 5.0, "--placements: a distance factor must be 0.2..5");
      check(std::abs(values[1]) <= 70.0, "--placements: a turn must be within -70..70 deg");
      s.placements.push_back({values[0], values[1]});
      begin = end + 1;
    }
    check(s.placements.size() <= 8, "--placements: at most 8");
  }
  if (c.mixed_frames) {
    check(*c.mixed_frames >= 0 && *c.mixed_frames <= 10000, "--mixed-frames must be 0..10000");
    s.mixed_frames = *c.mixed_frames;
  }
  if (c.pixel_sigma_px) {
    check(*c.pixel_sigma_px >= 0 && *c.pixel_sigma_px < 10, "--pixel-sigma must be in [0, 10) px");
    s.sensor.pixel_sigma_px = *c.pixel_sigma_px;
  }
  if (c.no_depth_noise) s.sensor.depth_noise = false;
  if (!c.depth_noise.empty()) s.sensor.depth_noise_law = sim::depth_noise_from_string(c.depth_noise);
  if (c.no_flying_pixels) s.sensor.flying_pixels = false;
  if (c.integer_depth) s.sensor.integer_depth_lookup = true;
  if (c.holes) {
    check(*c.holes >= 0 && *c.holes <= 1000, "--holes must be 0..1000");
    s.sensor.holes_per_frame = *c.holes;
  }
  if (c.dark_dropout) {
    check(*c.dark_dropout >= 0 && *c.dark_dropout <= 1, "--dark-dropout must be a probability in [0, 1]");
    s.sensor.dark_square_dropout = *c.dark_dropout;
  }
  if (c.image_noise) {
    check(*c.image_noise >= 0 && *c.image_noise <= 50, "--image-noise must be 0..50 grey levels");
    s.sensor.image_noise_sigma = *c.image_noise;
  }
  if (c.blur_px) {
    check(*c.blur_px >= 0 && *c.blur_px <= 5, "--blur must be 0..5 px");
    s.sensor.blur_sigma_px = *c.blur_px;
  }
  const auto gain = [](const ServoMap& nominal, double pct) {
    check(pct > -50 && pct < 50, "gain errors must be within +-50 %");
    return ServoMap(nominal.rest_us(), nominal.gain_rad_per_us() * (1 + pct / 100), nominal.min_us(), nominal.max_us());
  };
  if (c.pan_gain_error_pct) s.truth.pan_servo = gain(s.pan_nominal, *c.pan_gain_error_pct);
  if (c.tilt_gain_error_pct) s.truth.tilt_servo = gain(s.tilt_nominal, *c.tilt_gain_error_pct);
  s = sim::with_servo_shape(std::move(s), sim::servo_shape_from_string(c.servos));
  for (sim::ServoBehaviour* b : {&s.pan_behaviour, &s.tilt_behaviour}) {
    if (c.backlash_us) {
      check(*c.backlash_us >= 0 && *c.backlash_us <= 100, "--backlash-us must be 0..100");
      b->backlash_us = *c.backlash_us;
    }
    if (c.deadband_us) {
      check(*c.deadband_us >= 0 && *c.deadband_us <= 100, "--deadband-us must be 0..100");
      b->deadband_us = *c.deadband_us;
    }
    if (c.jitter_us) {
      check(*c.jitter_us >= 0 && *c.jitter_us <= 100, "--jitter-us must be 0..100");
      b->jitter_us = *c.jitter_us;
    }
  }
}

}  // namespace

int run_sim(const SimCommand& command, std::ostream& out, std::ostream& err) {
  try {
    sim::Scenario scenario = sim::scenario_by_name(command.preset, command.seed);
    apply_overrides(command, scenario);
    const bool terminal = ::isatty(STDERR_FILENO) != 0;
    render::DatasetWriteOptions options;
    options.images = !command.no_images;
    options.intrinsics = !command.no_intrinsics;
    options.threads = command.threads;
    if (terminal) {
      options.progress = [&err](int done, int total) {
        err << "\rpt_sim: rendering frame " << done << "/" << total << (done == total ? "\n" : "") << std::flush;
      };
    }
    render::write_dataset(scenario, command.out, options);
    const std::size_t frames = sim::sweep_pulses(scenario).size();
    out << "pt_sim: wrote " << command.out << ": preset " << scenario.name << ", seed " << command.seed << ", "
        << frames << " frames of " << scenario.board.cols << " x " << scenario.board.rows << " corners";
    if (options.images) {
      out << ", " << scenario.truth.camera.width << " x " << scenario.truth.camera.height << " images"
          << (scenario.sensor.has_depth ? " with depth" : " (RGB only)");
    }
    if (command.no_intrinsics) out << "; rig.yaml gives no intrinsics";
    out << "; the truth is in truth.yaml\n";
    return kExitOk;
  } catch (const std::exception& e) {
    err << "pt_sim: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
