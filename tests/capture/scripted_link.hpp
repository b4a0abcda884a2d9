// A board for the live session's tests that does what it is told at once, within the
// firmware's default limits, records the moves and keeps a simulated clock.
#pragma once

#include <utility>
#include <vector>

#include "pantilt/core/servo_map.hpp"
#include "pantilt/device/servo_link.hpp"

namespace pantilt::capture {

class ScriptedLink : public device::ServoLink {
 public:
  void move(double pan_us, double tilt_us) override {
    const device::ServoLimits& l = board_limits;
    if (pan_us < l.pan_min_us || pan_us > l.pan_max_us || tilt_us < l.tilt_min_us || tilt_us > l.tilt_max_us) {
      throw device::DeviceError("refused");
    }
    moves.emplace_back(quantise_pulse_us(pan_us), quantise_pulse_us(tilt_us));
  }
  device::ServoStatus status() override {
    device::ServoStatus s;
    s.pan_us = s.target_pan_us = moves.empty() ? 1500 : moves.back().first;
    s.tilt_us = s.target_tilt_us = moves.empty() ? 1500 : moves.back().second;
    s.settled = s.attached = true;
    return s;
  }
  device::ServoLimits limits() override { return board_limits; }
  device::ServoStatus wait_until_settled(double) override { return status(); }
  std::string firmware() const override { return "scripted"; }
  /// A simulated clock: waiting takes no real time.
  double now_s() override { return clock_s; }
  void wait_s(double seconds) override {
    if (seconds > 0.0) clock_s += seconds;
  }
  double clock_s = 0.0;
  std::vector<std::pair<double, double>> moves;
  device::ServoLimits board_limits{600, 2400, 600, 2400};
};

}  // namespace pantilt::capture
