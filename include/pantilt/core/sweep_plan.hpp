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

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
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
/// gives the axes' points within the error they have with the camera known, their directions
/// about 2.4x it (docs/benchmarks.md, bench/zhang_images.py). Where the
/// board cannot come to half its distance wholly in view, the first is as near as it can, or
/// farther (distance_placement_factor).
inline const std::vector<BoardPlacement>& standard_placements() {
  static const std::vector<BoardPlacement> placements{{0.5, 0.0}, {1.0, 45.0}, {1.0, -45.0}};
  return placements;
}

/// How near the board can come with all of it in view, as a factor of its distance: of the
/// board seen at `corners_px` (its inner corners at rest, row-major, `cols` a row, in an image
/// `width` x `height`), the smallest factor down to the standard nearer placement's at which
/// every corner, with the 2 corner spacings beyond it that its outer squares and their white
/// border need, stays inside the image. A board brought along its line of sight to `f` of its
/// distance grows about its centre's pixel: a corner at depth rho times the centre's by
/// rho / (rho - 1 + f), rho from the corner spacings (the mean's over the corner's own: a
/// board turned towards the camera grows most at its nearer edge). 1 or more: it cannot come
/// nearer.
inline double nearest_placement_factor(const std::vector<Eigen::Vector2d>& corners_px, int cols, int width, int height) {
  const double standard = standard_placements().front().distance_factor;
  const int n = int(corners_px.size());
  if (cols < 2 || n < 2 * cols || n % cols != 0) return standard;
  const int rows = n / cols;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& c : corners_px) centre += c / double(n);
  // Each corner's spacing: the mean distance to its neighbours along its row and column.
  std::vector<double> spacing(std::size_t(n), 0.0);
  double mean_spacing = 0.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d& p = corners_px[std::size_t(r * cols + c)];
      double sum = 0.0;
      int count = 0;
      for (const auto& [dr, dc] : {std::pair{0, 1}, std::pair{0, -1}, std::pair{1, 0}, std::pair{-1, 0}}) {
        if (r + dr < 0 || r + dr >= rows || c + dc < 0 || c + dc >= cols) continue;
        sum += (corners_px[std::size_t((r + dr) * cols + c + dc)] - p).norm();
        ++count;
      }
      spacing[std::size_t(r * cols + c)] = sum / count;
      mean_spacing += sum / count / n;
    }
  }
  if (!(mean_spacing > 0.0)) return standard;
  const double size[2] = {double(width), double(height)};
  const auto fits = [&](double f) {
    for (int i = 0; i < n; ++i) {
      const double rho = mean_spacing / spacing[std::size_t(i)];
      const double growth = rho / (rho - 1 + f);
      if (!(growth > 0.0)) return false;
      for (int axis = 0; axis < 2; ++axis) {
        const double offset = corners_px[std::size_t(i)][axis] - centre[axis];
        const double reach = (std::abs(offset) + 2.0 * spacing[std::size_t(i)]) * growth;
        const double room = offset >= 0 ? size[axis] - 1 - centre[axis] : centre[axis];
        if (reach > room) return false;
      }
    }
    return true;
  };
  if (fits(standard)) return standard;
  if (!fits(1.0)) return 1.0;
  double low = standard, high = 1.0;  // low does not fit, high does
  for (int k = 0; k < 30; ++k) (fits((low + high) / 2) ? high : low) = (low + high) / 2;
  return high;
}

/// The distance factor of the placement that tells the focal length from the board's distance
/// (the standard placements' first): as near as the board fits wholly in view
/// (nearest_placement_factor), down to the standard 0.5; where it cannot come nearer than 0.8 of
/// its distance (a large board, near already), 1.5 times farther instead: a board that fills
/// most of the view has squares of tens of pixels, still found at two thirds of their size.
/// Rounded up to 0.05, as a user would measure it.
inline double distance_placement_factor(const std::vector<Eigen::Vector2d>& corners_px, int cols, int width, int height) {
  const double nearest = std::ceil(nearest_placement_factor(corners_px, cols, width, height) / 0.05 - 1e-9) * 0.05;
  return nearest <= 0.8 + 1e-9 ? nearest : 1.5;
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
