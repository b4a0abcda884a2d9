// pt_sim's work, apart from its command line: build the scenario, apply the overrides, write.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

namespace pantilt::apps {

struct SimCommand {
  std::string preset;
  std::uint64_t seed = 1;
  std::string out;
  bool no_images = false;
  bool no_intrinsics = false;
  unsigned threads = 0;
  // Overrides of the preset's values (unset: the preset's own).
  std::optional<int> pan_frames;
  std::optional<int> tilt_frames;
  std::optional<int> mixed_frames;
  std::optional<int> stations;
  std::optional<int> tilt_stations;
  std::optional<std::string> placements;  // "F:D,F:D": distance factor and turn (deg) of each
  std::optional<double> pixel_sigma_px;
  bool no_depth_noise = false;
  bool no_flying_pixels = false;
  bool integer_depth = false;
  std::string depth_noise;
  std::optional<int> holes;
  std::optional<double> dark_dropout;
  std::optional<double> image_noise;
  std::optional<double> blur_px;
  std::optional<double> pan_gain_error_pct;
  std::optional<double> tilt_gain_error_pct;
  std::optional<double> backlash_us;
  std::optional<double> deadband_us;
  std::optional<double> jitter_us;
  std::string servos = "preset";  // the true maps' shape: preset, straight or s-shaped (sim::ServoShape)
  bool noise_free = false;
};

/// Returns the exit code: 0 written, 2 bad input or a failure to write (nothing is left behind).
int run_sim(const SimCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
