/// @file turn.hpp
/// A joint turn held as its cosine and sine, a pair of them (pan, tilt), and the choice of the
/// turn + 2 pi k that suits the limits: the aim solvers' angles (aim.hpp).
#pragma once

#include <cmath>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::aim_detail {

/// A joint turn held as its cosine and sine, so that the closed form and Newton's small steps
/// build rotations without trigonometric calls; the angle is read off once at the end.
struct Turn {
  double cos = 1.0;
  double sin = 0.0;

  static Turn of(double angle_rad) {
    if (angle_rad == 0.0) return {};  // the rest pose, the usual `from`
    return {std::cos(angle_rad), std::sin(angle_rad)};
  }

  /// The angle in (-pi, pi].
  double angle() const { return std::atan2(sin, cos); }

  /// cos(this - other), which grows as the two turns get nearer.
  double closeness(const Turn& other) const { return cos * other.cos + sin * other.sin; }

  /// This turn followed by `delta`: angle-addition formulas, with sin and cos of a small delta
  /// from their Taylor series, cut where the first omitted term is below 1e-20 (Newton's last
  /// steps are tiny, and the series is their critical path).
  Turn then(double delta) const {
    double c = 0.0;
    double s = 0.0;
    const double d2 = delta * delta;
    if (d2 < 1e-6) {  // |delta| < 1e-3: the next terms are delta^5/120 and delta^6/720
      s = delta * (1.0 + d2 * (-1.0 / 6));
      c = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24));
    } else if (d2 < 0.25) {  // |delta| < 0.5: the next terms are below 1e-22
      s = delta * (1.0 + d2 * (-1.0 / 6 + d2 * (1.0 / 120 + d2 * (-1.0 / 5040 + d2 * (1.0 / 362880 +
          d2 * (-1.0 / 39916800 + d2 * (1.0 / 6227020800.0 + d2 * (-1.0 / 1307674368000.0 +
          d2 * (1.0 / 355687428096000.0)))))))));
      c = 1.0 + d2 * (-0.5 + d2 * (1.0 / 24 + d2 * (-1.0 / 720 + d2 * (1.0 / 40320 + d2 * (-1.0 / 3628800 +
          d2 * (1.0 / 479001600.0 + d2 * (-1.0 / 87178291200.0 + d2 * (1.0 / 20922789888000.0 +
          d2 * (-1.0 / 6402373705728000.0)))))))));
    } else {
      c = std::cos(delta);
      s = std::sin(delta);
    }
    return {cos * c - sin * s, sin * c + cos * s};
  }
};

/// A (pan, tilt) pair of turns.
struct TurnPair {
  Turn pan;
  Turn tilt;
  JointAngles angles() const { return {pan.angle(), tilt.angle()}; }
  /// Grows as the pair gets nearer `other` (the sum of the cosines of the differences).
  double closeness(const TurnPair& other) const {
    return pan.closeness(other.pan) + tilt.closeness(other.tilt);
  }
};

/// The angle + 2 pi k nearest `reference`.
inline double nearest_turn(double angle_rad, double reference_rad) {
  return angle_rad - 2.0 * kPi * std::round((angle_rad - reference_rad) * (0.5 / kPi));
}

/// The angle + 2 pi k within [min, max] nearest `reference`, or the one nearest `reference`
/// if none is within the limits.
inline double wrap_into_limits(double angle_rad, double reference_rad, double min_rad, double max_rad) {
  const double nearest = nearest_turn(angle_rad, reference_rad);
  double best = nearest;
  double best_distance = HUGE_VAL;
  for (int k = -2; k <= 2; ++k) {
    const double candidate = nearest + 2.0 * kPi * k;
    if (candidate < min_rad || candidate > max_rad) continue;
    if (std::abs(candidate - reference_rad) < best_distance) {
      best = candidate;
      best_distance = std::abs(candidate - reference_rad);
    }
  }
  return best;
}

/// The distance between two poses in the joint space (rad).
inline double pose_distance(const JointAngles& a, const JointAngles& b) {
  const double pan = a.pan_rad - b.pan_rad;
  const double tilt = a.tilt_rad - b.tilt_rad;
  return std::sqrt(pan * pan + tilt * tilt);
}

}  // namespace pantilt::aim_detail
