/// @file servo_map.hpp
/// The affine map between a hobby servo's pulse width and the joint angle,
///   angle_rad = gain_rad_per_us * (pulse_us - rest_us),
/// with the servo's limits in microseconds (and so in radians), and quantisation to the
/// firmware's 0.5 us step. rest_us defines angle zero, i.e. the world (rest) frame.
///
/// Backlash (optional, from a calibration that saw moves from both sides): a move settles
/// backlash_us / 2 short of its pulse, against the direction of approach, and a servo that is
/// not moved holds; the power-on pose is angle zero at rest_us. So a servo with backlash lands
/// where the map says when it arrives from below at pulse_us(angle) + backlash_us / 2: the
/// pulses aiming gives (aim.hpp), after a take-up move when coming from above
/// (take_up_pulse_us).
///
/// Invariants: gain_rad_per_us > 0 (the axis direction carries the sign: a larger pulse turns
/// positively about it), min_us < max_us, min_us <= rest_us <= max_us, 0 <= backlash_us and
/// below a quarter of the range.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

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

  double angle_rad(double pulse_us) const { return gain_rad_per_us_ * (pulse_us - rest_us_); }
  double pulse_us(double angle_rad) const { return rest_us_ + angle_rad / gain_rad_per_us_; }
  /// The pulse that settles the servo at `angle_rad` when the move arrives from below.
  double pulse_from_below_us(double angle_rad) const { return pulse_us(angle_rad) + backlash_us_ / 2; }

  /// The joint angles at the pulse limits (min_rad < 0 < max_rad unless rest sits on a limit).
  double min_rad() const { return angle_rad(min_us_); }
  double max_rad() const { return angle_rad(max_us_); }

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
    return map;
  }
  /// Whether the map was calibrated at `pulse_us` (true when the range is unknown).
  bool pulse_calibrated(double pulse_us) const {
    return !(pulse_us < calibrated_low_us_) && !(pulse_us > calibrated_high_us_);
  }

  /// The pulse for an angle, rounded to the firmware's 0.5 us step.
  double quantised_pulse_us(double angle_rad) const { return quantise_pulse_us(pulse_us(angle_rad)); }

  /// The empty string when the invariants hold, else what is wrong (for error messages).
  std::string invariant_violation() const {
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


 private:
  double rest_us_;
  double gain_rad_per_us_;
  double min_us_;
  double max_us_;
  double backlash_us_ = 0.0;
  double calibrated_low_us_ = std::numeric_limits<double>::quiet_NaN();
  double calibrated_high_us_ = std::numeric_limits<double>::quiet_NaN();
};

/// The take-up move before commanding `pulse_us` (a pulse from pulse_from_below_us) when the
/// servo was last commanded to `from_us`: empty when the move already arrives from below or
/// the servo has no backlash; else a pulse at least twice the backlash (and 10 us) below,
/// within the limits, from which the final move arrives from below.
inline std::optional<double> take_up_pulse_us(const ServoMap& map, double pulse_us, double from_us) {
  if (map.backlash_us() == 0.0 || from_us < pulse_us) return std::nullopt;
  const double below_us = std::max(2.0 * map.backlash_us(), 10.0);
  return std::max(map.min_us(), std::floor((pulse_us - below_us) / kPulseStep_us) * kPulseStep_us);
}

/// The pose to move to before commanding the pulses (pan_us, tilt_us, on the firmware's step)
/// when the servos were last commanded to (from_pan_us, from_tilt_us): empty when neither
/// servo needs a take-up (take_up_pulse_us); else each servo at its take-up pulse, or at its
/// final pulse when it needs none.
inline std::optional<std::pair<double, double>> take_up_pose_us(const ServoMap& pan_servo, const ServoMap& tilt_servo,
                                                                double pan_us, double tilt_us, double from_pan_us,
                                                                double from_tilt_us) {
  const std::optional<double> pan = take_up_pulse_us(pan_servo, pan_us, from_pan_us);
  const std::optional<double> tilt = take_up_pulse_us(tilt_servo, tilt_us, from_tilt_us);
  if (!pan && !tilt) return std::nullopt;
  return std::pair{pan.value_or(pan_us), tilt.value_or(tilt_us)};
}

}  // namespace pantilt
