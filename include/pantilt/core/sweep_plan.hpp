/// @file sweep_plan.hpp
/// The calibration sweep's commanded pulses, the same for the synthetic rig and a live
/// session: the rest pose (the world frame), then pan from its low end to its high end with
/// tilt at rest, then pan back at rest and tilt from its low end to its high end. Each joint's
/// first pose is reached from above and every later one from below, so backlash acts the same
/// way on all of a sweep's poses but the first, and the return of pan to rest shows it the
/// other way (the calibration estimates it from both). Only the first frame has both rest
/// pulses; a sweep pose that falls on rest is moved off it by one step.
///
/// Then, when asked for, the diagonal ("mixed") poses that move both servos, so that the board
/// visits the image's four corners, where lens distortion shows most and a cross-shaped sweep
/// never looks: two rows, tilt low then tilt high, each `fraction` of the way from rest to the
/// tilt range's end, and in each row pan from low to high, spread evenly over `fraction` of
/// its range either side of rest. Pan is reached from below within a row and tilt in the
/// second row; each row's first pose comes from above in pan (and the first row's from above
/// in tilt), as the sweeps' first poses do.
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

/// A placement of the board away from the first one's (the sweep's other stations), for
/// telling a camera's focal length from the board's distance: its centre at
/// `distance_factor` of the first board's distance from the camera, along the same line, and
/// the board turned by `turn_deg` about its own vertical (its y axis) through its centre. Each
/// is swept as the first is, from rest.
struct BoardPlacement {
  double distance_factor = 1.0;
  double turn_deg = 0.0;
};

/// The placements a live session asks for, in order: nearer (half the distance), then
/// turned 45 deg one way and the other. With all three a camera calibrated from the sweep
/// comes within 1.2x of its axes' error with the camera known (docs/benchmarks.md).
inline const std::vector<BoardPlacement>& standard_placements() {
  static const std::vector<BoardPlacement> placements{{0.5, 0.0}, {1.0, 45.0}, {1.0, -45.0}};
  return placements;
}

struct MixedPoses {
  int frames = 0;          ///< 0: none; 1: one pose, pan high and tilt high
  double fraction = 0.85;  ///< of the way from rest to each range's ends
};

/// (pan_us, tilt_us) per frame, on the firmware's 0.5 us step.
inline std::vector<std::pair<double, double>> sweep_plan(double pan_rest_us, double tilt_rest_us, const SweepRange& pan,
                                                         const SweepRange& tilt, const MixedPoses& mixed = {}) {
  std::vector<std::pair<double, double>> pulses{{pan_rest_us, tilt_rest_us}};
  // Off rest by one step into the range (a rest at the range's top, as a station's can be at
  // the servo's limit, is left downward).
  const auto off_rest = [](double pulse_us, double rest_us, const SweepRange& range) {
    if (pulse_us != rest_us) return pulse_us;
    return pulse_us + kPulseStep_us > range.high_us ? pulse_us - kPulseStep_us : pulse_us + kPulseStep_us;
  };
  const auto at = [](const SweepRange& r, int i) {
    return r.frames == 1 ? r.low_us : r.low_us + (r.high_us - r.low_us) * i / (r.frames - 1);
  };
  for (int i = 0; i < pan.frames; ++i) {
    pulses.emplace_back(off_rest(quantise_pulse_us(at(pan, i)), pan_rest_us, pan), tilt_rest_us);
  }
  for (int i = 0; i < tilt.frames; ++i) {
    pulses.emplace_back(pan_rest_us, off_rest(quantise_pulse_us(at(tilt, i)), tilt_rest_us, tilt));
  }
  const auto toward = [&](double rest_us, double end_us) {
    return rest_us + mixed.fraction * (end_us - rest_us);
  };
  const int rows = mixed.frames >= 2 ? 2 : 1;
  for (int row = 0, done = 0; row < rows && mixed.frames > 0; ++row) {
    const double tilt_us =
        off_rest(quantise_pulse_us(rows == 1 || row == 1 ? toward(tilt_rest_us, tilt.high_us) : toward(tilt_rest_us, tilt.low_us)),
                 tilt_rest_us, tilt);
    const int in_row = (mixed.frames - done) / (rows - row);
    const SweepRange across{rows == 1 ? toward(pan_rest_us, pan.high_us) : toward(pan_rest_us, pan.low_us),
                            toward(pan_rest_us, pan.high_us), in_row};
    for (int i = 0; i < in_row; ++i) {
      pulses.emplace_back(off_rest(quantise_pulse_us(at(across, i)), pan_rest_us, across), tilt_us);
    }
    done += in_row;
  }
  return pulses;
}

}  // namespace pantilt
