// The synthetic rig as a camera: the pose comes from a pulse source, the preset's true servos
// (sim::SimulatedRig: gain, backlash, deadband and jitter) move there, and the frame is
// observed and rendered. The "sim:PRESET[:SEED]" source reads the pulses from the file
// pt_fwsim writes the widths it measures on the pins to ("PAN_US TILT_US SIM_TIME_S", each PWM
// frame): a grab waits until the simulated clock has run two PWM frames past the moment of the
// grab, so the widths are those of the settled command, and rounds them to the hardware's
// 0.5 us step (the measurement's resolution is ~0.06 us).
#include "pantilt/capture/sim_camera.hpp"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <thread>

#include "capture/cameras.hpp"
#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/render/render.hpp"
#include "pantilt/render/truth.hpp"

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

/// The widths in `path` once the simulated clock ran two 20 ms PWM frames past the first
/// reading, on the firmware's step.
std::pair<double, double> fresh_widths(const std::string& path, double timeout_s, const std::string& preset) {
  constexpr double kTwoFrames_s = 0.045;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  Widths first = read_widths(path);
  for (;;) {
    const Widths now = read_widths(path);
    if (first.time_s < 0) first = now;
    if (first.time_s >= 0 && now.time_s >= first.time_s + kTwoFrames_s) {
      return {quantise_pulse_us(now.pan_us), quantise_pulse_us(now.tilt_us)};
    }
    if (std::chrono::steady_clock::now() > deadline) {
      throw Error("--camera sim:" + preset + ": no fresh pulse widths in " + path + " for " + std::to_string(timeout_s) +
                  " s (is pt_fwsim running, and is it the board on --device?)");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

/// The scenario as a live session starts it: the board at one station; the session adds the
/// others as it asks for them (move_board).
sim::Scenario one_station(sim::Scenario scenario) {
  scenario.stations = 1;
  scenario.tilt_stations = 0;
  scenario.placements.clear();
  return scenario;
}

class SimCamera : public Camera {
 public:
  SimCamera(sim::Scenario scenario, std::function<std::pair<double, double>()> pulses_us, std::string source)
      : scenario_(one_station(std::move(scenario))),
        pulses_us_(std::move(pulses_us)),
        source_(std::move(source)),
        rig_(scenario_, sim::kLiveServoStream),
        rays_(scenario_.truth.camera) {}

  CapturedFrame grab() override {
    const auto [pan_us, tilt_us] = pulses_us_();
    replay(pan_us, tilt_us);
    const render::RenderedFrame rendered = render::render_frame(scenario_, seen_.back(), rays_);
    return {rendered.color, rendered.depth};
  }

  /// The servos moved to the pulses and the frame observed there (truth.yaml's record), without
  /// its image: a kept frame's account, and the first half of a grab.
  void replay(double pan_us, double tilt_us) override {
    const JointAngles settled = rig_.move_to(pan_us, tilt_us);
    seen_.push_back(sim::observe_frame(board_at_, int(seen_.size()), pan_us, tilt_us, settled, sim::kLiveCornerStream));
    seen_.back().station = station_;
  }
  void passed_through(double pan_us, double tilt_us) override { rig_.move_to(pan_us, tilt_us); }
  bool has_depth() const override { return scenario_.sensor.has_depth; }
  CapturedFrame look() override {
    CapturedFrame frame = grab();
    seen_.pop_back();
    return frame;
  }
  bool move_board(int station, const std::optional<BoardPlacement>& placement) override {
    // The session's stations: first those turned about pan (sim::Scenario::stations counts
    // them), then the placements (Scenario::placements), numbered on.
    station_ = station;
    if (placement) {
      scenario_.placements.push_back(*placement);
      if (sim::station_count(scenario_) != station + 1) {
        throw InputError("sim camera: placement at station " + std::to_string(station) + " follows " +
                         std::to_string(sim::station_count(scenario_) - 2) + " stations");
      }
    } else {
      scenario_.stations = std::max(scenario_.stations, station + 1);
    }
    board_at_ = sim::at_station(scenario_, station);
    return true;
  }
  std::string truth_yaml() const override { return render::format_truth(scenario_, seen_); }
  std::string description() const override {
    return "sim:" + scenario_.name + " (seed " + std::to_string(scenario_.seed) + ", " + source_ + ")";
  }

 private:
  sim::Scenario scenario_;
  std::function<std::pair<double, double>()> pulses_us_;
  std::string source_;
  sim::SimulatedRig rig_;
  render::RayMap rays_;
  std::vector<sim::FrameObservation> seen_;  ///< every frame grabbed, for truth.yaml
  int station_ = 0;                          ///< where the board stands (sim::station_board)
  sim::Scenario board_at_ = scenario_;        ///< the scenario with its board there
};

}  // namespace

std::unique_ptr<Camera> make_sim_camera(const sim::Scenario& scenario, std::function<std::pair<double, double>()> pulses_us,
                                        const std::string& source) {
  return std::make_unique<SimCamera>(scenario, std::move(pulses_us), source);
}

namespace {

class WidthsPoses : public TruePoseSource {
 public:
  WidthsPoses(const sim::Scenario& scenario, std::string path)
      : rig_(scenario, sim::kLiveServoStream), path_(std::move(path)), name_(scenario.name) {}
  double now_s() override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  void wait_s(double seconds) override {
    if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }
  JointAngles true_angles_at(double /*t_s*/) override {
    // The widths now: pt_fwsim publishes them every PWM frame (20 ms), the firmware slewing.
    const Widths w = read_widths(path_);
    if (w.time_s < 0) {
      throw Error("sim target camera (" + name_ + "): no pulse widths in " + path_ +
                  " (is pt_fwsim running, and is it the board on --device?)");
    }
    return rig_.move_to(quantise_pulse_us(w.pan_us), quantise_pulse_us(w.tilt_us));
  }

 private:
  sim::SimulatedRig rig_;
  std::string path_;
  std::string name_;
};

}  // namespace

std::unique_ptr<TruePoseSource> widths_pose_source(const sim::Scenario& scenario, const std::string& widths_file) {
  return std::make_unique<WidthsPoses>(scenario, widths_file);
}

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
  const sim::Scenario scenario = sim::scenario_by_name(preset, seed);
  if (options.widths_file.empty()) {
    throw InputError("--camera sim:" + preset +
                     " needs the simulated board's measured widths: run pt_fwsim with --link PATH and pass "
                     "--device PATH (its widths go to PATH.widths), or give --sim-widths FILE");
  }
  auto pulses = [path = options.widths_file, timeout_s = options.timeout_s, preset] {
    return fresh_widths(path, timeout_s, preset);
  };
  return {make_sim_camera(scenario, pulses, "widths from " + options.widths_file), render::dataset_rig(scenario)};
}

}  // namespace pantilt::capture
