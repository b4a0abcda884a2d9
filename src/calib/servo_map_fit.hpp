// The servo-map fit (not installed): a servo's map (gain, backlash, curve, stations' offsets)
// from the angles a fit recovered for its moves, the choice of its form, and the moves left out
// of it. Needs no Ceres problem: what it needs of the fit is the angles' covariance
// (AngleCovariance), so it is tested on synthetic angles (tests/calib/servo_map_fit_test.cpp).
//
// The map as fitted to the moves' angles:
//   angle = gain y + bend(y) - offset(station),   y = pulse - rest - approach backlash / 2
// (ServoMap: the curve bend(y) = sum_k c_k (y / scale)^(k + 2), none for a line; one offset
// per station whose angles are known only up to one, Moves::offset_stations), by least
// squares over the free moves (Gauss-Newton: the backlash enters through y). The number of
// curve terms, 0 (a line) to 4, is the one with the least corrected Akaike information
// criterion n ln(RSS / n) + 2p + 2p(p + 1) / (n - p - 1) over the moves, with at least 6
// moves per parameter added and no curve that turns back within them. (BIC's heavier penalty
// chose too few terms for a four-term bend, and its sigmas then ran 30 % short of the spread
// over seeds: AICc's match it within 10 %, Calibrate.BendingMapsGainAndBendSigmas...) The
// sigmas combine the servo's own scatter (deadband, jitter: the residuals) with the angles'
// estimation covariance from the fit, whose off-diagonal part (errors shared through the
// board's corners) the residuals cannot show.
//
// A move far off the map the others give is left out of it and named (MoveOffMap): its pulse is
// not the one the servo turned by (frames.csv mistyped, a servo that did not follow), and one
// such move would bend the map by tens of percent.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <vector>

#include "moves.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/pointing_error.hpp"

namespace pantilt::calib::detail {

/// What the map fit needs of the fit that recovered the angles: the covariance C of its
/// eliminated angle blocks (every free move's angle, pan's then tilt's), as each one's variance
/// and the quadratic form a -> a^T C a (a: one row per eliminated angle).
struct AngleCovariance {
  Eigen::VectorXd variances;
  std::function<Eigen::MatrixXd(const Eigen::MatrixXd&)> quadratic;
};

/// A move left out of a servo's map: its frame and pulse, how far its angle is from the map
/// the other moves give, and their robust scatter about it.
struct MoveOffMap {
  int frame = 0;
  double pulse_us = 0.0;
  double miss_rad = 0.0;   ///< its angle less the map's at its pulse
  double scale_rad = 0.0;  ///< the other moves' robust scatter about the map
};

/// A move this far from the map the other moves give, in units of their robust scatter, is
/// not a servo's scatter: deadband, jitter and a bend the map leaves out stay within a few
/// (Gaussian scatter passes 5 once in 3 million moves), a pulse mistyped by 10 us is tens.
constexpr double kOffMapScatters = 8.0;

struct ServoFit {
  double gain = 0.0;
  double gain_sigma = 0.0;
  double backlash_us = 0.0;
  bool both_ways = false;
  ServoCurve curve;  ///< empty: the data chose a line
  Eigen::MatrixXd curve_covariance;  ///< the curve's coefficients' (rad^2)
  /// The servo's own angle variance (the residuals' scatter less the angles' estimation
  /// variance), at least the latter: the refinement's prior is never far firmer than the data.
  double servo_variance = 0.0;
  std::vector<ServoSample> samples;  ///< the free moves against the fitted map
  std::vector<MoveOffMap> off_map;   ///< the moves left out of it, in order
  int moves = 0;                     ///< the moves it was fitted to
  /// A move still far off the map when a fifth of them was left out already (the map, not
  /// single pulses, is wrong then).
  bool still_off_map = false;
  /// The rest pulse's score test: whether the moves' map turns from another pulse than the
  /// rest (the map held through it; freed, it would move by `rest_shift_us`, 1-sigma
  /// `rest_shift_sigma_us`). `rest_statistic`: a
  /// chi-square of one degree of freedom when the rest is right, the residuals' variance that
  /// of the angles' estimation and the servo's own scatter; NaN when untestable (no more moves
  /// than the map's parameters + 1).
  double rest_statistic = std::numeric_limits<double>::quiet_NaN();
  double rest_explained = 0.0;  ///< the share of the map's residuals freeing it takes up
  double rest_shift_us = 0.0;
  double rest_shift_sigma_us = 0.0;
  /// What the moves tell of the bend whatever map was chosen (SweepBends, core
  /// pointing_error.hpp): the terms of degree 2 and 3 of a map with both over the same moves,
  /// scaled to the farthest, with their sigmas from the same covariance as the chosen map's
  /// (the angles' estimation covariance and the servo's scatter about the chosen map). Beyond
  /// the moves a bow grows as the square of the distance from rest, an S as its cube: the
  /// predicted error there takes both from it.
  SweepBends sweep_bends;
};

/// A rest pulse is named when its test is beyond kRestPulseLimit (chi-square(1) at 1 - 1e-4),
/// its shift beyond kRestShiftFloor_us (six of the firmware's pulse steps, 0.3 deg at a hobby
/// servo's gain) and it takes up at least half of the map's residuals: a rest frame taken
/// before the servo settled, or a map that does not turn from rest. The test alone runs hot on
/// sweeps that are right: a servo's deadband and backlash leave its map through rest up to 1.3
/// us off (over 24 correct sweeps of the four presets), which a precise sweep sees (a statistic
/// of hundreds for 0.2 us with a 0.005 us sigma) and no command can tell; and a camera's
/// misfit leaks into the maps (distortion left out: 1.3 us, a fifth of the residuals). A shift
/// of the rest trades against the backlash where a sweep runs one way and back: 10 us off on
/// the paper rig's pan comes out 7.3 +- 0.5 us, the backlash 20.8 us for 3.
constexpr double kRestPulseLimit = 15.14;
constexpr double kRestShiftFloor_us = 3.0;
constexpr double kRestShare = 0.5;

/// The servo whose rest pulse's test (Result::held_tests) is the strongest beyond the limits,
/// if any, named in a diagnostic (one: a rest far off in one servo's map leaks a little into
/// the other's through the angles both fits share).
void name_rest_pulse(Result& result);

/// Whether a map may bend, and how its curve terms are chosen (Options' servo_curves,
/// curve_criterion, curve_penalty).
struct CurveRule {
  bool curves = true;
  CurveCriterion criterion = CurveCriterion::gated;
  double penalty = 6.63;
};
CurveRule curve_rule(const Options& options);

/// The map of one servo from its moves' angles (`all`, whose moves it marks off_map when it
/// leaves them out), the moves' angles being the covariance's eliminated blocks from
/// `first_angle` on; `variance_factor` scales that covariance; `rule`: its form's choice.
ServoFit fit_servo(Moves& all, double rest_us, const AngleCovariance& covariance, Eigen::Index first_angle,
                   double variance_factor, const CurveRule& rule);

/// The servo map a fit gives one joint (`servo`: 0 pan, 1 tilt): fit_servo over its moves, their
/// samples and the moves it left out recorded in `result` (each told of in its warnings); with
/// `into_model`, the model's map of that servo and the joint's gain and bend sigmas from it.
ServoFit fit_joint_map(const Input& input, const JointView& view, Moves& moves, std::size_t servo,
                       const AngleCovariance& covariance, Eigen::Index first_angle, double variance_factor,
                       const Options& options, bool into_model, Result& result);

/// A servo's map from its nominal one (rest, limits), a gain, a backlash and a curve over the
/// pulses it was calibrated over; a backlash estimate below zero is noise about none (the
/// servo model has no negative play).
ServoMap servo_map(const Input& input, const JointView& joint, double gain, double backlash_us, const ServoCurve& curve);

/// A bending map's slopes beyond its calibrated range, from the sweep: at each end the chord
/// (the mean slope over the range, ServoMap::mean_slope_rad_per_us) plus the end slope's
/// difference d from it, shrunk as a prior on d says: d * t^2 / (t^2 + var d), the posterior
/// mean of a difference drawn from N(0, t^2) and seen with var d (from the curve coefficients'
/// covariance: d is linear in them; the gain cancels), t the difference a typical hobby servo's
/// bow makes over this range (kServoSlopeChange). The end slope is the least determined part
/// of a fitted polynomial, and a curve chosen at all is one whose fit ran high: shrunk by d's
/// own size (d^2 / (d^2 + var d)) a curve found by chance on a straight servo kept 90 % of a
/// 3.5-sigma slope and missed at 55 deg by 9x the oracle. Where the sweep tells d far better
/// than a typical bow is (var d << t^2) the map follows its trend, where not it goes on as a
/// straight map fitted to the sweep would. (docs/aiming.md, "Beyond the sweep", measures it.)
/// A line is returned as it is.
ServoMap with_fitted_beyond_slopes(const ServoMap& map, const Eigen::MatrixXd& curve_covariance);

/// The map's bend where it is largest (ServoMap::bend_extreme) and its 1-sigma from the
/// curve coefficients' covariance, deg, into the joint's uncertainty (0 for a line).
void bend_uncertainty(const ServoMap& map, const Eigen::MatrixXd& curve_covariance, JointUncertainty& uncertainty);
/// The sweep's bends (ServoFit::sweep_bends), deg, into the joint's uncertainty.
void sweep_bend_uncertainty(const SweepBends& bends, JointUncertainty& uncertainty);

}  // namespace pantilt::calib::detail
