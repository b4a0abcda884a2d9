/// @file sweep_plan.hpp
/// The calibration sweep's commanded pulses, the same for the synthetic rig and a live
/// session: the rest pose (the world frame), then pan from its low end to its high end with
/// tilt at rest, then pan back at rest and tilt from its low end to its high end. Each joint's
/// first pose is reached from above and every later one from below, so backlash acts the same
/// way on all of a sweep's poses but the first, and the return of pan to rest shows it the
/// other way (the calibration estimates it from both). Only the first frame has both rest
/// pulses; a sweep pose that falls on rest is moved off it by one step.
#pragma once

#include <utility>
#include <vector>

#include "pantilt/core/servo_map.hpp"

namespace pantilt {

struct SweepRange {
  double low_us = 0.0;
  double high_us = 0.0;
  int frames = 0;
};

/// (pan_us, tilt_us) per frame, on the firmware's 0.5 us step.
inline std::vector<std::pair<double, double>> sweep_plan(double pan_rest_us, double tilt_rest_us, const SweepRange& pan,
                                                         const SweepRange& tilt) {
  std::vector<std::pair<double, double>> pulses{{pan_rest_us, tilt_rest_us}};
  const auto off_rest = [](double pulse_us, double rest_us) {
    return pulse_us == rest_us ? pulse_us + kPulseStep_us : pulse_us;
  };
  const auto at = [](const SweepRange& r, int i) {
    return r.frames == 1 ? r.low_us : r.low_us + (r.high_us - r.low_us) * i / (r.frames - 1);
  };
  for (int i = 0; i < pan.frames; ++i) {
    pulses.emplace_back(off_rest(quantise_pulse_us(at(pan, i)), pan_rest_us), tilt_rest_us);
  }
  for (int i = 0; i < tilt.frames; ++i) {
    pulses.emplace_back(pan_rest_us, off_rest(quantise_pulse_us(at(tilt, i)), tilt_rest_us));
  }
  return pulses;
}

}  // namespace pantilt
