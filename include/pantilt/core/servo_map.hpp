/// @file servo_map.hpp
/// The map between a hobby servo's pulse width and the joint angle: a line,
///   angle_rad = gain_rad_per_us * (pulse_us - rest_us),
/// or (a calibration that saw the servo bend) that line plus a curve over the calibrated
/// pulses [calibrated_low_us, calibrated_high_us]:
///   angle_rad = gain_rad_per_us * x + sum_k c_k (x / scale_us)^(k + 2),   x = pulse_us - rest_us
/// (ServoCurve; c_k in rad, k from 0), so gain_rad_per_us stays the slope at rest. Beyond the
/// calibrated pulses the map goes on from the curve's end along a straight line: by default of
/// the curve's end slope there; a calibration sets each end's slope (with_beyond_slopes) between
/// that and the curve's mean slope over the range (its chord, mean_slope_rad_per_us: what a
/// straight map fitted to the sweep goes on with) by how well the sweep determined the end slope
/// against a typical servo's bow (kServoSlopeChange; calib's servo-map fit): the end slope is the
/// least determined part of a fitted polynomial. The map
/// rises strictly over the limits; pulse_us inverts it to 1e-9 us. With the servo's limits in
/// microseconds (and so in radians), and quantisation to the firmware's 0.5 us step. rest_us
/// defines angle zero, i.e. the world (rest) frame.
///
/// Backlash (optional, from a calibration that saw moves from both sides): a move settles
/// backlash_us / 2 short of its pulse, against the direction of approach, and a servo that is
/// not moved holds; the power-on pose is angle zero at rest_us. So a servo with backlash lands
/// where the map says when it arrives from below at pulse_us(angle) + backlash_us / 2: the
/// pulses aiming gives (aim.hpp), after a take-up move when coming from above
/// (servo_approach).
///
/// Invariants: gain_rad_per_us > 0 (the axis direction carries the sign: a larger pulse turns
/// positively about it), min_us < max_us, min_us <= rest_us <= max_us, 0 <= backlash_us and
/// below a quarter of the range; a curve needs the calibrated range and keeps the slope
/// positive over it.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt {

/// The firmware's pulse resolution: Timer1 ticks of 0.5 us (prescaler 8 at 16 MHz).
inline constexpr double kPulseStep_us = 0.5;

/// The pulse range of hobby servos, which the firmware never leaves (its hard limits): the
/// limits of a nominal map when the user gives none.
inline constexpr double kHobbyMin_us = 500.0;
inline constexpr double kHobbyMax_us = 2500.0;

/// Rounds a pulse width to the nearest step the firmware can make (ties away from zero).
inline double quantise_pulse_us(double pulse_us) {
  return std::round(pulse_us / kPulseStep_us) * kPulseStep_us;
}

/// How much a hobby servo's slope may change over its half-travel, relative (1 sigma): its map
/// departs from a line by up to a degree or two towards the ends of its travel; 2.5 % is the
/// slope's change of a bow of 1.1 deg over 90 (the synthetic rigs' bows are 0.7 deg RMS on the
/// random preset, 1.1 on the paper's pan, 1.3 on the desk's). A prior, not a measurement: what
/// a sweep cannot tell about a servo's bend, the predicted error beyond the sweep
/// (pointing_error.hpp) and the slope a calibrated map goes on with there (calib's servo-map
/// fit) take from it (docs/aiming.md measures both).
inline constexpr double kServoSlopeChange = 0.025;

/// A servo map's bend away from its tangent at rest (see the file comment): the terms of
/// degree 2, 3, ... of a polynomial in (pulse_us - rest_us) / scale_us.
struct ServoCurve {
  double scale_us = 1.0;
  std::vector<double> coefficients_rad;  ///< of degree 2, 3, ...

  bool empty() const { return coefficients_rad.empty(); }
  /// The bend (rad) at x = pulse_us - rest_us, and its slope (rad/us).
  double bend_rad(double x_us) const {
    const double u = x_us / scale_us;
    double sum = 0.0;
    for (std::size_t k = coefficients_rad.size(); k-- > 0;) sum = sum * u + coefficients_rad[k];
    return sum * u * u;
  }
  double bend_slope_rad_per_us(double x_us) const {
    const double u = x_us / scale_us;
    double sum = 0.0;
    for (std::size_t k = coefficients_rad.size(); k-- > 0;) sum = sum * u + double(k + 2) * coefficients_rad[k];
    return sum * u / scale_us;
  }
  /// The bend and its slope at x in one pass (Horner's scheme for both).
  void evaluate(double x_us, double& bend, double& slope) const {
    const double u = x_us / scale_us;
    double sum = 0.0;
    double slope_sum = 0.0;
    for (std::size_t k = coefficients_rad.size(); k-- > 0;) {
      sum = sum * u + coefficients_rad[k];
      slope_sum = slope_sum * u + double(k + 2) * coefficients_rad[k];
    }
    bend = sum * u * u;
    slope = slope_sum * u / scale_us;
  }
  /// Over x = pulse_us - rest_us in [low_x_us, high_x_us], sampled finely (512 steps): where
  /// the bend is largest in size, and its value there (rad).
  std::pair<double, double> extreme(double low_x_us, double high_x_us) const {
    std::pair<double, double> best{low_x_us, bend_rad(low_x_us)};
    for (int i = 1; i <= kSamples; ++i) {
      const double x = low_x_us + (high_x_us - low_x_us) * i / kSamples;
      if (std::abs(bend_rad(x)) > std::abs(best.second)) best = {x, bend_rad(x)};
    }
    return best;
  }
  /// The map gain_rad_per_us x + bend(x) over the same samples, its exact slope at each:
  /// where it rises least and its slope there (rad/us; not positive: the map turns back), and
  /// its largest curvature |f''| (rad/us^2, from neighbouring slopes' differences).
  struct SlopeProfile {
    double least_at_x_us = 0.0;
    double least_slope = HUGE_VAL;
    double most_curvature = 0.0;
  };
  SlopeProfile slope_profile(double gain_rad_per_us, double low_x_us, double high_x_us) const {
    SlopeProfile profile;
    profile.least_at_x_us = low_x_us;
    const double step = (high_x_us - low_x_us) / kSamples;
    double previous = 0.0;
    for (int i = 0; i <= kSamples; ++i) {
      const double x = low_x_us + (high_x_us - low_x_us) * i / kSamples;
      const double slope = gain_rad_per_us + bend_slope_rad_per_us(x);
      if (!(slope >= profile.least_slope)) {
        profile.least_at_x_us = x;
        profile.least_slope = slope;
      }
      if (i > 0 && step > 0.0) profile.most_curvature = std::max(profile.most_curvature, std::abs(slope - previous) / step);
      previous = slope;
    }
    return profile;
  }

 private:
  static constexpr int kSamples = 512;
};

class ServoMap {
 public:
  /// A 1500 us centred servo of 0.09 deg/us over 500..2500 us (the common hobby servo).
  ServoMap() : ServoMap(1500.0, deg_to_rad(0.09), kHobbyMin_us, kHobbyMax_us) {}

  /// Throws InputError when an invariant does not hold.
  ServoMap(double rest_us, double gain_rad_per_us, double min_us, double max_us,
           double backlash_us = 0.0)
      : rest_us_(rest_us), gain_rad_per_us_(gain_rad_per_us), min_us_(min_us), max_us_(max_us),
        backlash_us_(backlash_us) {
    if (const std::string problem = invariant_violation(); !problem.empty()) {
      throw InputError("ServoMap: " + problem);
    }
  }

  double rest_us() const { return rest_us_; }
  double gain_rad_per_us() const { return gain_rad_per_us_; }
  double min_us() const { return min_us_; }
  double max_us() const { return max_us_; }
  double backlash_us() const { return backlash_us_; }

  double angle_rad(double pulse_us) const {
    if (curve_.empty()) return gain_rad_per_us_ * (pulse_us - rest_us_);
    double slope = 0.0;
    return angle_and_slope(pulse_us, slope);
  }
  /// The map's slope at `pulse_us` (rad/us): the gain for a line.
  double slope_rad_per_us(double pulse_us) const {
    if (curve_.empty()) return gain_rad_per_us_;
    double slope = 0.0;
    angle_and_slope(pulse_us, slope);
    return slope;
  }
  /// The pulse at which the map reaches `angle_rad`: for a curve, Newton's method from the
  /// tangent at rest (a few steps: the map is nearly straight), kept inside a bracket should it
  /// wander; the map rises strictly, so the root is unique.
  double pulse_us(double angle_rad) const {
    double pulse = rest_us_ + angle_rad / gain_rad_per_us_;
    if (curve_.empty() || !std::isfinite(pulse)) return pulse;
    // Newton's error after a step of s is at most C s^2, C = max|f''| / (2 min f') over the
    // curve (newton_constant_): stop once that is below 1e-10 us.
    const auto converged = [&](double step) { return std::abs(step) < 1e-9 || newton_constant_ * step * step < 1e-10; };
    for (int i = 0; i < 8; ++i) {
      double slope = 0.0;
      const double step = (angle_and_slope(pulse, slope) - angle_rad) / slope;
      pulse -= step;
      if (converged(step)) return pulse;
    }
    double low = pulse - 1.0;
    double high = pulse + 1.0;
    for (double step = 1.0; this->angle_rad(low) > angle_rad; step *= 2) low -= step;
    for (double step = 1.0; this->angle_rad(high) < angle_rad; step *= 2) high += step;
    for (int i = 0; i < 200; ++i) {
      const double error = this->angle_rad(pulse) - angle_rad;
      if (error == 0.0) return pulse;
      (error > 0 ? high : low) = pulse;
      double next = pulse - error / slope_rad_per_us(pulse);
      if (!(next >= low && next <= high)) next = (low + high) / 2;
      const double step = next - pulse;
      pulse = next;
      if (converged(step)) return pulse;
    }
    return pulse;
  }
  /// The pulse that settles the servo at `angle_rad` when the move arrives from below.
  double pulse_from_below_us(double angle_rad) const { return pulse_us(angle_rad) + backlash_us_ / 2; }

  /// The joint angles at the pulse limits (min_rad < 0 < max_rad unless rest sits on a limit).
  double min_rad() const { return curve_.empty() ? angle_rad(min_us_) : min_rad_; }
  double max_rad() const { return curve_.empty() ? angle_rad(max_us_) : max_rad_; }

  bool pulse_within_limits(double pulse_us) const { return pulse_us >= min_us_ && pulse_us <= max_us_; }

  /// The pulses a calibration saw this servo at (its sweep's lowest and highest): beyond them
  /// the map is extrapolated. NaN when unknown (a nominal map, an older calibration file).
  double calibrated_low_us() const { return calibrated_low_us_; }
  double calibrated_high_us() const { return calibrated_high_us_; }
  /// A copy that knows its calibrated pulses. Throws InputError unless low <= high, finite.
  ServoMap with_calibrated_range(double low_us, double high_us) const {
    if (!(std::isfinite(low_us) && std::isfinite(high_us) && low_us <= high_us)) {
      std::ostringstream problem;
      problem << "ServoMap: the calibrated range " << low_us << ".." << high_us << " us must be finite and rise";
      throw InputError(problem.str());
    }
    ServoMap map = *this;
    map.calibrated_low_us_ = low_us;
    map.calibrated_high_us_ = high_us;
    map.beyond_given_ = false;
    return map.checked();
  }
  /// The bend over the calibrated range (empty: a line).
  const ServoCurve& curve() const { return curve_; }
  /// A curve's mean slope over the calibrated range (its chord, rad/us); the gain for a line.
  double mean_slope_rad_per_us() const { return curve_.empty() ? gain_rad_per_us_ : mean_slope_; }
  /// The slopes the map goes on with below and above its calibrated range (rad/us): the gain
  /// for a line; a curve's end slopes unless with_beyond_slopes set others.
  std::pair<double, double> beyond_slopes_rad_per_us() const {
    if (curve_.empty()) return {gain_rad_per_us_, gain_rad_per_us_};
    return {beyond_low_, beyond_high_};
  }
  /// A copy of a bending map that goes on with these slopes beyond its calibrated range.
  /// Throws InputError unless the map bends and both slopes are positive and finite.
  ServoMap with_beyond_slopes(double low_rad_per_us, double high_rad_per_us) const {
    if (curve_.empty()) throw InputError("ServoMap: only a bending map has slopes of its own beyond its calibrated range");
    if (!(low_rad_per_us > 0.0 && high_rad_per_us > 0.0 && std::isfinite(low_rad_per_us) && std::isfinite(high_rad_per_us))) {
      std::ostringstream problem;
      problem << "ServoMap: the slopes beyond the calibrated range (" << low_rad_per_us << ", " << high_rad_per_us
              << " rad/us) must be positive: the map rises";
      throw InputError(problem.str());
    }
    ServoMap map = *this;
    map.beyond_given_ = true;
    map.beyond_low_ = low_rad_per_us;
    map.beyond_high_ = high_rad_per_us;
    return map.checked();
  }
  /// Where over the calibrated range the map departs furthest from its tangent at rest (us),
  /// and by how much (rad, signed); {rest_us, 0} for a line.
  std::pair<double, double> bend_extreme() const {
    if (curve_.empty()) return {rest_us_, 0.0};
    const auto [x_us, bend] = curve_.extreme(calibrated_low_us_ - rest_us_, calibrated_high_us_ - rest_us_);
    return {rest_us_ + x_us, bend};
  }
  /// A copy that bends by `curve` over its calibrated range. Throws InputError when the range
  /// is unknown, the scale is not positive or the map would not rise strictly over the limits.
  ServoMap with_curve(ServoCurve curve) const {
    ServoMap map = *this;
    map.curve_ = std::move(curve);
    map.beyond_given_ = false;
    if (map.curve_.empty()) return map.checked();
    if (!std::isfinite(calibrated_low_us_)) throw InputError("ServoMap: a curve needs the calibrated range it covers");
    if (!(map.curve_.scale_us > 0.0 && std::isfinite(map.curve_.scale_us))) {
      throw InputError("ServoMap: the curve's scale_us must be a positive number");
    }
    return map.checked();
  }
  /// A copy with another backlash (the curve and calibrated range kept). Throws InputError
  /// when an invariant does not hold.
  ServoMap with_backlash(double backlash_us) const {
    ServoMap map = *this;
    map.backlash_us_ = backlash_us;
    return map.checked();
  }
  /// A copy with other limits (the curve and calibrated range kept).
  ServoMap with_limits(double min_us, double max_us) const {
    ServoMap map = *this;
    map.min_us_ = min_us;
    map.max_us_ = max_us;
    return map.checked();
  }

  /// The larger of its two half-travels: from rest to the farther limit (us).
  double half_travel_us() const { return std::max(rest_us_ - min_us_, max_us_ - rest_us_); }

  /// Whether the map was calibrated at `pulse_us` (true when the range is unknown).
  bool pulse_calibrated(double pulse_us) const {
    return !(pulse_us < calibrated_low_us_) && !(pulse_us > calibrated_high_us_);
  }

  /// The pulse for an angle, rounded to the firmware's 0.5 us step.
  double quantised_pulse_us(double angle_rad) const { return quantise_pulse_us(pulse_us(angle_rad)); }

  /// The empty string when the invariants hold, else what is wrong (for error messages).
  std::string invariant_violation() const {
    if (std::string problem = line_violation(); !problem.empty() || curve_.empty()) return problem;
    return curve_violation(curve_profile(), rest_us_);
  }

 private:
  /// invariant_violation's part for the line (gain, limits, rest, backlash).
  std::string line_violation() const {
    const bool finite = std::isfinite(rest_us_) && std::isfinite(gain_rad_per_us_) &&
                        std::isfinite(min_us_) && std::isfinite(max_us_) && std::isfinite(backlash_us_);
    if (finite && gain_rad_per_us_ > 0.0 && min_us_ < max_us_ && rest_us_ >= min_us_ && rest_us_ <= max_us_ &&
        backlash_us_ >= 0.0 && backlash_us_ < (max_us_ - min_us_) / 4) {
      return {};
    }
    std::ostringstream problem;
    if (!finite) {
      problem << "rest_us, gain_rad_per_us, min_us, max_us and backlash_us must be finite numbers";
    } else if (!(gain_rad_per_us_ > 0.0)) {
      problem << "gain_rad_per_us is " << gain_rad_per_us_
              << "; it must be positive (a larger pulse turns positively about the axis "
                 "direction; flip the direction instead)";
    } else if (!(min_us_ < max_us_)) {
      problem << "min_us " << min_us_ << " must be below max_us " << max_us_;
    } else if (!(backlash_us_ >= 0.0 && backlash_us_ < (max_us_ - min_us_) / 4)) {
      problem << "backlash_us " << backlash_us_ << " must be at least 0 and below a quarter of the range";
    } else if (rest_us_ < min_us_ || rest_us_ > max_us_) {
      problem << "rest_us " << rest_us_ << " is outside the limits [" << min_us_ << ", " << max_us_
              << "]";
    }
    return problem.str();
  }

  /// The map, its invariants checked (InputError otherwise), a curve's angle limits and
  /// Newton's error bound kept.
  ServoMap checked() const {
    if (const std::string problem = line_violation(); !problem.empty()) throw InputError("ServoMap: " + problem);
    ServoMap map = *this;
    if (curve_.empty()) return map;
    const ServoCurve::SlopeProfile profile = curve_profile();
    if (const std::string problem = curve_violation(profile, rest_us_); !problem.empty()) throw InputError("ServoMap: " + problem);
    double slope = 0.0;
    const double low_x = calibrated_low_us_ - rest_us_;
    const double high_x = calibrated_high_us_ - rest_us_;
    map.mean_slope_ = high_x > low_x ? (gain_rad_per_us_ * (high_x - low_x) + curve_.bend_rad(high_x) - curve_.bend_rad(low_x)) /
                                           (high_x - low_x)
                                     : gain_rad_per_us_ + curve_.bend_slope_rad_per_us(low_x);
    if (!beyond_given_) {
      map.beyond_low_ = gain_rad_per_us_ + curve_.bend_slope_rad_per_us(low_x);
      map.beyond_high_ = gain_rad_per_us_ + curve_.bend_slope_rad_per_us(high_x);
    }
    map.min_rad_ = map.angle_and_slope(min_us_, slope);
    map.max_rad_ = map.angle_and_slope(max_us_, slope);
    // Newton's error bound from the curve's largest |f''| (widened by half for what the
    // samples miss) over its least slope.
    map.newton_constant_ = 1.5 * profile.most_curvature / (2 * profile.least_slope);
    return map;
  }

  /// A bending map's angle at `pulse_us`, and its slope there: the curve inside the
  /// calibrated range, beyond it a line of the beyond slope from its end.
  double angle_and_slope(double pulse_us, double& slope) const {
    const double x = pulse_us - rest_us_;
    const double inside = std::clamp(x, calibrated_low_us_ - rest_us_, calibrated_high_us_ - rest_us_);
    double bend = 0.0;
    double bend_slope = 0.0;
    curve_.evaluate(inside, bend, bend_slope);
    if (x == inside) {
      slope = gain_rad_per_us_ + bend_slope;
      return gain_rad_per_us_ * x + bend;
    }
    slope = x < inside ? beyond_low_ : beyond_high_;
    return gain_rad_per_us_ * inside + bend + slope * (x - inside);
  }

  /// The curve's slope profile over the calibrated range.
  ServoCurve::SlopeProfile curve_profile() const {
    return curve_.slope_profile(gain_rad_per_us_, calibrated_low_us_ - rest_us_, calibrated_high_us_ - rest_us_);
  }

  /// The curve must keep the map rising: its slope, sampled finely over the calibrated range
  /// (beyond it the beyond slopes, positive, hold), stays positive.
  static std::string curve_violation(const ServoCurve::SlopeProfile& profile, double rest_us) {
    if (profile.least_slope > 0.0 && std::isfinite(profile.least_slope)) return {};
    std::ostringstream problem;
    problem << "the curve's slope is " << profile.least_slope << " rad/us at " << rest_us + profile.least_at_x_us
            << " us; a servo map must rise over its whole calibrated range";
    return problem.str();
  }

  double rest_us_;
  double gain_rad_per_us_;
  double min_us_;
  double max_us_;
  double backlash_us_ = 0.0;
  double calibrated_low_us_ = std::numeric_limits<double>::quiet_NaN();
  double calibrated_high_us_ = std::numeric_limits<double>::quiet_NaN();
  ServoCurve curve_;
  double mean_slope_ = 0.0;  ///< a curve's chord slope over the calibrated range (checked())
  bool beyond_given_ = false;  ///< with_beyond_slopes set them; else the end slopes (checked())
  double beyond_low_ = 0.0;
  double beyond_high_ = 0.0;
  double min_rad_ = 0.0;  ///< a curve's angles at the limits (checked() keeps them)
  double max_rad_ = 0.0;
  double newton_constant_ = 0.0;  ///< pulse_us's bound on Newton's error, 1/us
};

/// How a servo reaches the angle a pulse from pulse_from_below_us stands for, within its
/// limits, when it was last commanded to `from_us`: the move arrives from below, after a
/// take-up move at least twice the backlash (and 10 us) below when it comes from above, or at
/// the lower limit when that is nearer. A take-up less than one backlash below leaves the play
/// where it was (the servo stays at the lower limit plus half the backlash); arriving from
/// above instead would need the pulse one backlash lower, below the same limit, so nothing
/// within the limits does better, and `short_us` says by how much the landing falls short.
/// Pulses on the firmware's step.
struct ServoApproach {
  double pulse_us = 0.0;             ///< the final pulse
  std::optional<double> take_up_us;  ///< the pulse to command first, when one is needed
  double short_us = 0.0;             ///< how far (in pulse) the servo may stay above the aimed angle
};

inline ServoApproach servo_approach(const ServoMap& map, double pulse_us, double from_us) {
  pulse_us = quantise_pulse_us(pulse_us);
  const double backlash_us = map.backlash_us();
  if (backlash_us == 0.0 || from_us < pulse_us) return {pulse_us, std::nullopt, 0.0};
  const double travel_us = std::max(2.0 * backlash_us, 10.0);
  const double take_up_us = std::max(map.min_us(), std::floor((pulse_us - travel_us) / kPulseStep_us) * kPulseStep_us);
  return {pulse_us, take_up_us, std::max(0.0, backlash_us - (pulse_us - take_up_us))};
}

/// Both servos' approaches (servo_approach) to the pulses (pan_us, tilt_us): the final pose,
/// and the take-up pose to command first when either servo needs one (the other servo at its
/// final pulse there).
struct PoseApproach {
  ServoApproach pan;
  ServoApproach tilt;
  bool needs_take_up() const { return pan.take_up_us.has_value() || tilt.take_up_us.has_value(); }
  std::pair<double, double> take_up_us() const {
    return {pan.take_up_us.value_or(pan.pulse_us), tilt.take_up_us.value_or(tilt.pulse_us)};
  }
};

inline PoseApproach pose_approach(const ServoMap& pan_servo, const ServoMap& tilt_servo, double pan_us, double tilt_us,
                                  double from_pan_us, double from_tilt_us) {
  return {servo_approach(pan_servo, pan_us, from_pan_us), servo_approach(tilt_servo, tilt_us, from_tilt_us)};
}

}  // namespace pantilt
