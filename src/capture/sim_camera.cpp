// The "sim:PRESET[:SEED]" camera: renders the synthetic rig at the pose the simulated board's
// measured pulse widths imply. pt_fwsim writes the widths it measures on the pins to a file
// ("PAN_US TILT_US SIM_TIME_S", each PWM frame); a grab waits until the simulated clock has
// run two PWM frames past the moment of the grab, so the widths are those of the settled
// command, rounds them to the hardware's 0.5 us step (the measurement's resolution is
// ~0.06 us), moves the preset's true servos there (sim::SimulatedRig: gain, backlash, deadband
// and jitter), observes and renders the frame.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "capture/cameras.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/sim/render.hpp"

namespace pantilt::capture {
namespace {

struct Widths {
  double pan_us = 0.0;
  double tilt_us = 0.0;
  double time_s = -1.0;  ///< simulated time; negative: no (readable) file yet
};

Widths read_widths(const std::string& path) {
  std::ifstream in(path);
  Widths w;
  if (!in || !(in >> w.pan_us >> w.tilt_us >> w.time_s)) return Widths{};
  return w;
}

class SimCamera : public Camera {
 public:
  SimCamera(sim::Scenario scenario, const CameraOptions& options)
      : scenario_(std::move(scenario)),
        options_(options),
        rig_(scenario_, sim::kLiveServoStream),
        rays_(scenario_.truth.camera) {
    if (options_.widths_file.empty()) {
      throw InputError("--camera sim:" + scenario_.name +
                       " needs the simulated board's measured widths: run pt_fwsim with --link PATH and pass "
                       "--device PATH (its widths go to PATH.widths), or give --sim-widths FILE");
    }
  }

  CapturedFrame grab() override {
    const Widths w = fresh_widths();
    const double pan_us = quantise_pulse_us(w.pan_us);
    const double tilt_us = quantise_pulse_us(w.tilt_us);
    const sim::FrameObservation seen = sim::observe_frame(scenario_, frames_, pan_us, tilt_us,
                                                          rig_.move_to(pan_us, tilt_us), sim::kLiveCornerStream);
    ++frames_;
    seen_.push_back(seen);
    const sim::RenderedFrame rendered = sim::render_frame(scenario_, seen, rays_);
    return {rendered.color, rendered.depth};
  }

  bool has_depth() const override { return scenario_.sensor.has_depth; }
  std::string truth_yaml() const override { return sim::format_truth(scenario_, seen_); }
  std::string description() const override {
    return "sim:" + scenario_.name + " (seed " + std::to_string(scenario_.seed) + ", widths from " +
           options_.widths_file + ")";
  }

 private:
  /// The widths once the simulated clock ran two 20 ms PWM frames past the first reading.
  Widths fresh_widths() const {
    constexpr double kTwoFrames_s = 0.045;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.timeout_s);
    Widths first = read_widths(options_.widths_file);
    for (;;) {
      const Widths now = read_widths(options_.widths_file);
      if (first.time_s < 0) first = now;
      if (first.time_s >= 0 && now.time_s >= first.time_s + kTwoFrames_s) return now;
      if (std::chrono::steady_clock::now() > deadline) {
        throw Error("--camera sim:" + scenario_.name + ": no fresh pulse widths in " + options_.widths_file +
                    " for " + std::to_string(options_.timeout_s) + " s (is pt_fwsim running, and is it the board on --device?)");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  sim::Scenario scenario_;
  CameraOptions options_;
  sim::SimulatedRig rig_;
  sim::RayMap rays_;
  int frames_ = 0;
  std::vector<sim::FrameObservation> seen_;
};

}  // namespace

OpenedCamera open_sim_camera(const std::string& spec, const CameraOptions& options) {
  const std::size_t colon = spec.find(':');
  const std::string preset = spec.substr(0, colon);
  std::uint64_t seed = 1;
  if (colon != std::string::npos) {
    const std::string text = spec.substr(colon + 1);
    std::size_t used = 0;
    try {
      seed = std::stoull(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (text.empty() || used != text.size()) {
      throw InputError("--camera sim:" + spec + ": the seed '" + text + "' is not a whole number (sim:PRESET[:SEED])");
    }
  }
  sim::Scenario scenario = sim::scenario_by_name(preset, seed);
  io::DatasetRig rig = sim::dataset_rig(scenario);
  return {std::make_unique<SimCamera>(std::move(scenario), options), rig};
}

}  // namespace pantilt::capture
