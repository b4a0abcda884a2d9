// The servo-map fit (servo_map_fit.hpp): the map's least squares, the choice of its curve
// terms, the moves left out of it, and its sigmas.
#include "servo_map_fit.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <optional>

#include "pantilt/core/detail/robust.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib::detail {
namespace {

/// The map's least-squares solution with `terms` curve terms: the parameters (gain, backlash
/// when estimated, the curve's, the offsets), the Jacobian of the model at it and the residuals.
struct MapSolution {
  Eigen::VectorXd x;
  Eigen::MatrixXd jacobian;
  Eigen::VectorXd residuals;
};

class MapModel {
 public:
  MapModel(std::vector<const Move*> free, double rest_us, bool both_ways, const std::vector<int>& offset_stations, int terms,
           double scale_us)
      : free_(std::move(free)), rest_us_(rest_us), both_ways_(both_ways), offset_stations_(offset_stations),
        terms_(terms), scale_us_(scale_us) {}

  int parameters() const { return curve_column() + terms_ + int(offset_stations_.size()); }
  int curve_column() const { return both_ways_ ? 2 : 1; }
  int offset_column() const { return curve_column() + terms_; }

  ServoCurve curve(const Eigen::VectorXd& x) const {
    ServoCurve curve;
    curve.scale_us = scale_us_;
    for (int k = 0; k < terms_; ++k) curve.coefficients_rad.push_back(x[curve_column() + k]);
    return curve;
  }
  double backlash_us(const Eigen::VectorXd& x) const { return both_ways_ ? x[1] : 0.0; }
  /// The same map turning from another rest pulse.
  MapModel with_rest(double rest_us) const {
    MapModel moved = *this;
    moved.rest_us_ = rest_us;
    return moved;
  }
  /// The same moves, backlash, offsets and scale with `terms` curve terms.
  MapModel with_terms(int terms) const {
    MapModel other = *this;
    other.terms_ = terms;
    return other;
  }
  /// The residuals and the Jacobian at `x`.
  MapSolution evaluated(const Eigen::VectorXd& x) const {
    MapSolution at;
    evaluate(x, at);
    at.x = x;
    return at;
  }

  /// Gauss-Newton from the line through rest of slope `gain_start`.
  MapSolution solve(double gain_start) const {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(parameters());
    x[0] = gain_start;
    MapSolution solution;
    for (int iteration = 0; iteration < 20; ++iteration) {
      evaluate(x, solution);
      const Eigen::VectorXd step = solution.jacobian.colPivHouseholderQr().solve(solution.residuals);
      x += step;
      if (step.norm() <= 1e-12 * (1.0 + x.norm())) break;
    }
    evaluate(x, solution);
    solution.x = x;
    return solution;
  }

 private:
  void evaluate(const Eigen::VectorXd& x, MapSolution& out) const {
    const Eigen::Index n = Eigen::Index(free_.size());
    out.jacobian = Eigen::MatrixXd::Zero(n, parameters());
    out.residuals.resize(n);
    const ServoCurve bend = curve(x);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Move& m = *free_[std::size_t(i)];
      const double y = m.pulse_us - rest_us_ - m.approach * backlash_us(x) / 2;
      double model = x[0] * y + bend.bend_rad(y);
      out.jacobian(i, 0) = y;
      if (both_ways_) out.jacobian(i, 1) = -m.approach / 2 * (x[0] + bend.bend_slope_rad_per_us(y));
      for (int k = 0; k < terms_; ++k) out.jacobian(i, curve_column() + k) = std::pow(y / scale_us_, k + 2);
      for (std::size_t s = 0; s < offset_stations_.size(); ++s) {
        if (m.station != offset_stations_[s]) continue;
        out.jacobian(i, offset_column() + Eigen::Index(s)) = -1.0;
        model -= x[offset_column() + Eigen::Index(s)];
      }
      out.residuals[i] = m.angle_rad - model;
    }
  }

  std::vector<const Move*> free_;
  double rest_us_;
  bool both_ways_;
  std::vector<int> offset_stations_;
  int terms_;
  double scale_us_;
};

/// The map the free moves carry (its curve terms chosen by AICc), the moves it was fitted to
/// and each one's row in the fit's eliminated angles (from the joint's first).
struct MapChoice {
  std::vector<const Move*> free;
  std::vector<std::size_t> move_index;
  std::vector<Eigen::Index> angle_row;
  std::optional<MapModel> model;
  MapSolution solution;
  int line_parameters = 0;
};

MapChoice choose_map(const Moves& all, double rest_us, const CurveRule& rule) {
  MapChoice choice;
  double scale_us = 0.0;
  double slope = 0.0;
  double spread = 0.0;
  double low_x = 0.0;  // the free moves' pulses from rest, rest included
  double high_x = 0.0;
  Eigen::Index row = 0;
  for (std::size_t i = 0; i < all.moves.size(); ++i) {
    const Move& m = all.moves[i];
    if (m.fixed) continue;
    ++row;
    if (m.off_map) continue;
    choice.free.push_back(&m);
    choice.move_index.push_back(i);
    choice.angle_row.push_back(row - 1);
    low_x = std::min(low_x, m.pulse_us - rest_us);
    high_x = std::max(high_x, m.pulse_us - rest_us);
    scale_us = std::max(scale_us, std::abs(m.pulse_us - rest_us));
    slope += m.angle_rad * (m.pulse_us - rest_us);
    spread += (m.pulse_us - rest_us) * (m.pulse_us - rest_us);
  }
  const bool both_ways = ran_both_ways(all.moves);
  const auto n = double(choice.free.size());
  const double gain_start = spread > 0.0 ? slope / spread : 0.0;
  // The curve terms the data can carry, each count weighed against the others by the rule's
  // criterion.
  choice.line_parameters = MapModel(choice.free, rest_us, both_ways, all.offset_stations, 0, 1.0).parameters();
  const int most_terms = rule.curves ? std::clamp(int((n - choice.line_parameters) / 6), 0, 4) : 0;
  double best_aicc = HUGE_VAL;
  double line_aicc = HUGE_VAL;
  MapSolution line_solution;
  for (int terms = 0; terms <= most_terms; ++terms) {
    MapModel model(choice.free, rest_us, both_ways, all.offset_stations, terms, std::max(scale_us, 1.0));
    MapSolution candidate = model.solve(gain_start);
    // A curve that turns back within the moves follows their noise, not a servo.
    if (terms > 0 && !(model.curve(candidate.x).slope_profile(candidate.x[0], low_x, high_x).least_slope > 0.0)) continue;
    const double rss = std::max(candidate.residuals.squaredNorm(), 1e-300);
    const double p = model.parameters();
    double penalty = 2 * p + 2 * p * (p + 1) / std::max(1.0, n - p - 1);
    if (rule.criterion == CurveCriterion::bic) penalty = p * std::log(n);
    if (rule.criterion == CurveCriterion::penalty) penalty = rule.penalty * p;
    const double aicc = n * std::log(rss / n) + penalty;
    if (terms == 0) {
      line_aicc = aicc;
      line_solution = candidate;
    }
    if (aicc < best_aicc) {
      best_aicc = aicc;
      choice.model = model;
      choice.solution = std::move(candidate);
    }
  }
  // Gated: AICc's choice of terms, but a curve at all only when it beats the line by the
  // penalty beyond AICc's own: whether the servo bends is asked strictly, how it bends is AICc's.
  if (rule.criterion == CurveCriterion::gated && choice.model && !choice.model->curve(choice.solution.x).empty() &&
      !(line_aicc - best_aicc > rule.penalty)) {
    choice.model = MapModel(choice.free, rest_us, both_ways, all.offset_stations, 0, std::max(scale_us, 1.0));
    choice.solution = std::move(line_solution);
  }
  return choice;
}

/// The moves' robust scatter about the map: the median absolute residual over that of a unit
/// normal (0.6745), at least the angles' own estimation sigma (noise-free moves have none).
double robust_scatter(const MapChoice& choice, const Eigen::VectorXd& angle_variances, Eigen::Index first_angle) {
  if (choice.free.empty()) return 1e-12;
  std::vector<double> misses;
  double variance = 0.0;
  for (std::size_t i = 0; i < choice.free.size(); ++i) {
    misses.push_back(std::abs(choice.solution.residuals[Eigen::Index(i)]));
    variance += angle_variances[first_angle + choice.angle_row[i]];
  }
  return std::max({pantilt::detail::median(misses) / pantilt::detail::kMedianAbsNormal,
                   std::sqrt(variance / double(misses.size())), 1e-12});
}

/// A move against a map it is not among: its residual (angle less the map's), and the spread
/// of the map's prediction there in units of the moves' own scatter, sqrt(1 + a (A^T A)^-1 a^T)
/// (a: the move's row of the map's Jacobian, A the map's moves').
struct MoveMiss {
  double miss_rad = 0.0;
  double prediction = 1.0;
};

MoveMiss miss_of(const MapChoice& choice, const Move& move, double rest_us, const Moves& all) {
  const MapModel& chosen = *choice.model;
  const ServoCurve curve = chosen.curve(choice.solution.x);
  const MapModel alone({&move}, rest_us, ran_both_ways(all.moves), all.offset_stations, int(curve.coefficients_rad.size()),
                       curve.scale_us);
  const MapSolution at = alone.evaluated(choice.solution.x);
  const Eigen::MatrixXd& a = choice.solution.jacobian;
  const Eigen::RowVectorXd row = at.jacobian.row(0);
  const double leverage = row * (a.transpose() * a).ldlt().solve(row.transpose());
  return {at.residuals[0], std::sqrt(1.0 + std::max(0.0, leverage))};
}

/// Of the three moves the map fits worst for their weight in it (the residual over sqrt(1 -
/// h), h the leverage: the leave-one-out measure, so that a move that pulled the map towards
/// itself is not hidden by it), the first that the map the other moves give misses by over
/// kOffMapScatters of their scatter and its prediction's spread there (8 times that at an
/// end pulse). `all` is left as it was.
std::optional<std::size_t> farthest_off_map(const Moves& all, const MapChoice& choice, double rest_us, const CurveRule& rule,
                                            const Eigen::VectorXd& angle_variances, Eigen::Index first_angle) {
  const Eigen::MatrixXd& a = choice.solution.jacobian;
  const Eigen::MatrixXd hat_inverse = (a.transpose() * a).ldlt().solve(Eigen::MatrixXd::Identity(a.cols(), a.cols()));
  // The moves at the lowest and highest pulse (that no other move shares) are tested against
  // a threshold 8 times higher: the map the others give reaches them only by extrapolation,
  // where a servo's real bend departs from it (by 11 scatters on one of 50 paper seeds' tilt
  // sweeps), while a mistyped pulse misses by hundreds.
  std::vector<double> pulses;
  for (const Move* m : choice.free) pulses.push_back(m->pulse_us);
  std::sort(pulses.begin(), pulses.end());
  const double lowest = pulses.size() >= 2 && pulses[0] != pulses[1] ? pulses.front() : -HUGE_VAL;
  const double highest =
      pulses.size() >= 2 && pulses[pulses.size() - 1] != pulses[pulses.size() - 2] ? pulses.back() : HUGE_VAL;
  // The three moves worst fitted for their weight, each tried against the map the others give.
  std::vector<std::pair<double, Eigen::Index>> worst;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    const double leverage = a.row(i) * hat_inverse * a.row(i).transpose();
    worst.emplace_back(std::abs(choice.solution.residuals[i]) / std::sqrt(std::max(1.0 - leverage, 1e-12)), i);
  }
  std::sort(worst.begin(), worst.end(), std::greater<>());
  for (std::size_t tried = 0; tried < std::min<std::size_t>(3, worst.size()); ++tried) {
    const std::size_t candidate = choice.move_index[std::size_t(worst[tried].second)];
    Moves without = all;
    leave_off_map(without, candidate);
    const MapChoice others = choose_map(without, rest_us, rule);
    const MoveMiss miss = miss_of(others, all.moves[candidate], rest_us, without);
    const double scatter = robust_scatter(others, angle_variances, first_angle);
    const double limit = kOffMapScatters * (all.moves[candidate].pulse_us == lowest || all.moves[candidate].pulse_us == highest ? 8.0 : 1.0);
    if (std::abs(miss.miss_rad) > limit * scatter * miss.prediction) return candidate;
  }
  return std::nullopt;
}

/// The covariance of a map's parameters over the choice's moves (`a`: its Jacobian there): the
/// angles' estimation covariance times the variance factor, whose off-diagonal part (errors
/// shared through the board's corners) the residuals cannot show, and the servo's own scatter.
Eigen::MatrixXd parameter_covariance(const MapChoice& choice, const Eigen::MatrixXd& a, const AngleCovariance& covariance,
                                     Eigen::Index first_angle, double variance_factor, double servo_variance) {
  const Eigen::MatrixXd ata_inverse = (a.transpose() * a).inverse();
  Eigen::MatrixXd a_of_all_angles = Eigen::MatrixXd::Zero(covariance.variances.size(), a.cols());
  for (Eigen::Index i = 0; i < a.rows(); ++i) a_of_all_angles.row(first_angle + choice.angle_row[std::size_t(i)]) = a.row(i);
  return ata_inverse * (variance_factor * covariance.quadratic(a_of_all_angles) + servo_variance * a.transpose() * a) *
         ata_inverse;
}

/// What the moves tell of the bend (ServoFit::sweep_bends), whatever map was chosen for them:
/// the chosen map's model with terms of degree 2 and 3 (scaled, as it is, to the farthest move),
/// with the same covariance as the chosen map's parameters. Not asked of fewer than 3 moves
/// beyond that map's parameters (all 0 then).
SweepBends measure_sweep_bends(const MapChoice& choice, const AngleCovariance& covariance, Eigen::Index first_angle,
                               double variance_factor, double servo_variance) {
  const MapModel probe = choice.model->with_terms(2);
  if (int(choice.free.size()) < probe.parameters() + 3) return {};
  const MapSolution solution = probe.solve(choice.solution.x[0]);
  const Eigen::MatrixXd x_covariance =
      parameter_covariance(choice, solution.jacobian, covariance, first_angle, variance_factor, servo_variance);
  const Eigen::Index bow = probe.curve_column(), s_bend = bow + 1;
  return {solution.x[bow], std::sqrt(x_covariance(bow, bow)), solution.x[s_bend], std::sqrt(x_covariance(s_bend, s_bend))};
}

/// A diagnostic of each move left out of a servo's map, and of a map the moves do not fit.
void diagnose_moves_off_map(Result& result, Servo servo, const ServoFit& fit) {
  for (const MoveOffMap& m : fit.off_map) {
    Diagnostic d;
    d.code = Diagnostic::Code::move_off_map;
    d.servo = servo;
    d.frame = m.frame;
    d.pulse_us = m.pulse_us;
    d.miss_rad = m.miss_rad;
    d.ratio = std::abs(m.miss_rad) / m.scale_rad;
    d.count = fit.moves;
    add_diagnostic(result, d);
  }
  if (fit.still_off_map) {
    Diagnostic d;
    d.code = Diagnostic::Code::map_still_off;
    d.servo = servo;
    d.ratio = kOffMapScatters;
    d.count = int(fit.off_map.size());
    add_diagnostic(result, d);
  }
}

/// The rest pulse's score test (ServoFit's rest_*): the residuals' column for a shift of the
/// rest pulse by central differences, its part the map's own parameters cannot take (c less
/// its projection on the map's Jacobian A), the shift c^T r / c^T c that part would make and
/// the residuals' variance along it, as the map's sigmas take them (the angles' estimation
/// covariance times the variance factor, and the servo's own scatter about the freed map).
void test_rest(const MapChoice& choice, double rest_us, const AngleCovariance& covariance, Eigen::Index first_angle,
               double variance_factor, double angle_variance, ServoFit& fit) {
  const double scatter_of_angles = variance_factor * angle_variance;
  const MapSolution& solution = choice.solution;
  const Eigen::MatrixXd& a = solution.jacobian;
  const Eigen::Index n = a.rows();
  if (n <= a.cols() + 1) return;
  constexpr double kStep_us = 0.01;
  // The model's derivative (A's convention): the residuals' is its negative.
  const Eigen::VectorXd column = (choice.model->with_rest(rest_us - kStep_us).evaluated(solution.x).residuals -
                                  choice.model->with_rest(rest_us + kStep_us).evaluated(solution.x).residuals) /
                                 (2 * kStep_us);
  const Eigen::VectorXd part = column - a * (a.transpose() * a).ldlt().solve(a.transpose() * column);
  const double information = part.squaredNorm();
  if (!(information > 1e-12 * column.squaredNorm())) return;
  const double gradient = part.dot(solution.residuals);
  // The servo's own scatter as the freed map leaves it: a rest that is off inflates the held
  // map's, and the test would then grow no stronger however far off the rest is.
  const double rss = solution.residuals.squaredNorm();
  const double freed_scatter = std::max(0.0, rss - gradient * gradient / information) / double(n - a.cols() - 1);
  const double freed_servo_variance = std::max(0.0, freed_scatter - (scatter_of_angles));
  Eigen::MatrixXd of_all_angles = Eigen::MatrixXd::Zero(covariance.variances.size(), 1);
  for (Eigen::Index i = 0; i < n; ++i) of_all_angles(first_angle + choice.angle_row[std::size_t(i)], 0) = part[i];
  const double variance = variance_factor * covariance.quadratic(of_all_angles)(0, 0) + freed_servo_variance * information;
  if (!(variance > 0.0)) return;
  fit.rest_statistic = gradient * gradient / variance;
  fit.rest_explained = rss > 0.0 ? std::min(1.0, gradient * gradient / information / rss) : 0.0;
  fit.rest_shift_us = gradient / information;
  fit.rest_shift_sigma_us = std::sqrt(variance) / information;
}

/// The rest pulse's test into the result's held tests.
void report_rest(Result& result, Servo servo, double rest_us, const ServoFit& fit) {
  if (!std::isfinite(fit.rest_statistic)) return;
  HeldTest t;
  t.quantity = HeldQuantity::rest_pulse;
  t.servo = servo;
  t.statistic = fit.rest_statistic;
  t.explained = fit.rest_explained;
  t.given = {rest_us};
  t.suggested = {rest_us + fit.rest_shift_us};
  t.sigma = {fit.rest_shift_sigma_us};
  result.held_tests.push_back(t);
}

}  // namespace

CurveRule curve_rule(const Options& options) {
  return {options.servo_curves, options.curve_criterion, options.curve_penalty};
}

ServoFit fit_servo(Moves& all, double rest_us, const AngleCovariance& covariance, Eigen::Index first_angle,
                   double variance_factor, const CurveRule& rule) {
  const Eigen::VectorXd& angle_variances = covariance.variances;
  // The map, and again without the move farthest off it while the others' map misses that one
  // by far: at most a fifth of the moves, and never so many that the line would lose its 4
  // spare moves.
  MapChoice choice = choose_map(all, rest_us, rule);
  const auto free_moves = int(std::count_if(all.moves.begin(), all.moves.end(), [](const Move& m) { return !m.fixed; }));
  bool still_off_map = false;
  while (const std::optional<std::size_t> off = farthest_off_map(all, choice, rest_us, rule, angle_variances, first_angle)) {
    const int left_out = free_moves - int(choice.free.size());
    if (left_out + 1 > free_moves / 5 || int(choice.free.size()) - 1 < choice.line_parameters + 4) {
      still_off_map = true;
      break;
    }
    leave_off_map(all, *off);
    choice = choose_map(all, rest_us, rule);
  }
  const bool both_ways = ran_both_ways(all.moves);
  const MapModel& model = *choice.model;
  const MapSolution& solution = choice.solution;
  const std::vector<const Move*>& free = choice.free;
  const Eigen::Index n = Eigen::Index(free.size());
  const int parameters = model.parameters();
  const Eigen::MatrixXd& a = solution.jacobian;
  const Eigen::VectorXd& x = solution.x;
  const double rss = solution.residuals.squaredNorm();
  const double scatter = n > parameters ? rss / double(n - parameters) : 0.0;
  double angle_variance = 0.0;  // the mean over the map's moves
  for (Eigen::Index i = 0; i < n; ++i) angle_variance += angle_variances[first_angle + choice.angle_row[std::size_t(i)]] / double(n);
  const double servo_variance = std::max(0.0, scatter - variance_factor * angle_variance);
  const Eigen::MatrixXd x_covariance =
      parameter_covariance(choice, a, covariance, first_angle, variance_factor, servo_variance);
  ServoFit fit;
  fit.gain = x[0];
  fit.gain_sigma = std::sqrt(x_covariance(0, 0));
  fit.backlash_us = model.backlash_us(x);
  fit.both_ways = both_ways;
  fit.curve = model.curve(x);
  const Eigen::Index terms = Eigen::Index(fit.curve.coefficients_rad.size());
  fit.curve_covariance = x_covariance.block(model.curve_column(), model.curve_column(), terms, terms);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Move& m = *free[std::size_t(i)];
    // The station's offset (its column's coefficient, with the column's sign) added back.
    double offset = 0.0;
    for (Eigen::Index c = model.offset_column(); c < parameters; ++c) offset += a(i, c) * x[c];
    fit.samples.push_back({m.pulse_us, m.approach, m.station, m.angle_rad - offset, solution.residuals[i]});
  }
  const double off_scatter = robust_scatter(choice, angle_variances, first_angle);
  for (const Move& m : all.moves) {
    if (m.off_map) fit.off_map.push_back({m.frame, m.pulse_us, miss_of(choice, m, rest_us, all).miss_rad, off_scatter});
  }
  fit.moves = int(n);
  fit.still_off_map = still_off_map;
  // Floored by the angles' variance from the noise model alone (unscaled: noise-free input
  // would otherwise give a zero sigma).
  fit.servo_variance = std::max(servo_variance, angle_variance);
  test_rest(choice, rest_us, covariance, first_angle, variance_factor, angle_variance, fit);
  fit.sweep_bends = measure_sweep_bends(choice, covariance, first_angle, variance_factor, servo_variance);
  return fit;
}

ServoFit fit_joint_map(const Input& input, const JointView& view, Moves& moves, std::size_t servo,
                       const AngleCovariance& covariance, Eigen::Index first_angle, double variance_factor,
                       const Options& options, bool into_model, Result& result) {
  const ServoFit fit =
      fit_servo(moves, view.nominal->rest_us(), covariance, first_angle, variance_factor, curve_rule(options));
  result.servo_samples[servo] = fit.samples;
  diagnose_moves_off_map(result, servo == 0 ? Servo::pan : Servo::tilt, fit);
  report_rest(result, servo == 0 ? Servo::pan : Servo::tilt, view.nominal->rest_us(), fit);
  if (into_model) {
    ServoMap& map = servo == 0 ? result.model.pan_servo : result.model.tilt_servo;
    JointUncertainty& uncertainty = servo == 0 ? result.pan : result.tilt;
    map = with_fitted_beyond_slopes(servo_map(input, view, fit.gain, fit.backlash_us, fit.curve), fit.curve_covariance);
    uncertainty.gain_pct = 100 * fit.gain_sigma / fit.gain;
    uncertainty.settle_deg = rad_to_deg(std::sqrt(fit.servo_variance));
    bend_uncertainty(map, fit.curve_covariance, uncertainty);
    sweep_bend_uncertainty(fit.sweep_bends, uncertainty);
  }
  return fit;
}

ServoMap servo_map(const Input& input, const JointView& joint, double gain, double backlash_us, const ServoCurve& curve) {
  const ServoMap& nominal = *joint.nominal;
  const auto [low, high] = calibrated_range(input, joint.pulse_us);
  return ServoMap(nominal.rest_us(), gain, nominal.min_us(), nominal.max_us(), std::max(0.0, backlash_us))
      .with_calibrated_range(low, high)
      .with_curve(curve);
}

namespace {

/// The bend is linear in the curve's coefficients c: bend(x) = terms(x) . c, bend'(x) =
/// slope_terms(x) . c (x = pulse - rest): its gradients in them.
Eigen::VectorXd curve_terms(const ServoCurve& curve, double x_us) {
  Eigen::VectorXd terms(Eigen::Index(curve.coefficients_rad.size()));
  for (Eigen::Index k = 0; k < terms.size(); ++k) terms[k] = std::pow(x_us / curve.scale_us, double(k + 2));
  return terms;
}

Eigen::VectorXd curve_slope_terms(const ServoCurve& curve, double x_us) {
  Eigen::VectorXd terms(Eigen::Index(curve.coefficients_rad.size()));
  for (Eigen::Index k = 0; k < terms.size(); ++k) {
    terms[k] = double(k + 2) * std::pow(x_us / curve.scale_us, double(k + 1)) / curve.scale_us;
  }
  return terms;
}

}  // namespace

ServoMap with_fitted_beyond_slopes(const ServoMap& map, const Eigen::MatrixXd& curve_covariance) {
  const ServoCurve& curve = map.curve();
  if (curve.empty()) return map;
  const double low_x = map.calibrated_low_us() - map.rest_us(), high_x = map.calibrated_high_us() - map.rest_us();
  if (!(high_x > low_x)) return map;
  const double chord = map.mean_slope_rad_per_us();
  const Eigen::VectorXd chord_terms = (curve_terms(curve, high_x) - curve_terms(curve, low_x)) / (high_x - low_x);
  // A typical bow's departure of the end slope from the chord over this range: its slope
  // changing by kServoSlopeChange over the half-travel, over the half-width of the range.
  const double typical = kServoSlopeChange * chord / map.half_travel_us() * (high_x - low_x) / 2;
  const auto beyond = [&](double end_x) {
    // d = bend'(end) - (bend(high) - bend(low)) / (high - low): its gradient in the coefficients.
    const Eigen::VectorXd gradient = curve_slope_terms(curve, end_x) - chord_terms;
    const double d = map.gain_rad_per_us() + curve.bend_slope_rad_per_us(end_x) - chord;
    const double variance = gradient.dot(curve_covariance * gradient);
    const double kept = typical * typical / (typical * typical + variance);
    return chord + kept * d;
  };
  return map.with_beyond_slopes(beyond(low_x), beyond(high_x));
}

void sweep_bend_uncertainty(const SweepBends& bends, JointUncertainty& uncertainty) {
  uncertainty.sweep_bow_deg = rad_to_deg(bends.bow_rad);
  uncertainty.sweep_bow_sigma_deg = rad_to_deg(bends.bow_sigma_rad);
  uncertainty.sweep_s_bend_deg = rad_to_deg(bends.s_bend_rad);
  uncertainty.sweep_s_bend_sigma_deg = rad_to_deg(bends.s_bend_sigma_rad);
}

void bend_uncertainty(const ServoMap& map, const Eigen::MatrixXd& curve_covariance, JointUncertainty& uncertainty) {
  const ServoCurve& curve = map.curve();
  if (curve.empty()) return;
  const auto [at_us, bend_rad] = map.bend_extreme();
  const Eigen::VectorXd gradient = curve_terms(curve, at_us - map.rest_us());
  uncertainty.bend_deg = rad_to_deg(bend_rad);
  uncertainty.bend_sigma_deg = rad_to_deg(std::sqrt(gradient.dot(curve_covariance * gradient)));
}

void name_rest_pulse(Result& result) {
  const HeldTest* strongest = nullptr;
  for (const HeldTest& t : result.held_tests) {
    if (t.quantity != HeldQuantity::rest_pulse || !(t.statistic > kRestPulseLimit) ||
        !(std::abs(t.suggested[0] - t.given[0]) > kRestShiftFloor_us) || t.explained < kRestShare) {
      continue;
    }
    if (strongest == nullptr || t.statistic > strongest->statistic) strongest = &t;
  }
  if (strongest == nullptr) return;
  const ServoMap& map = strongest->servo == Servo::pan ? result.model.pan_servo : result.model.tilt_servo;
  Diagnostic d;
  d.code = Diagnostic::Code::held_quantity_off;
  d.quantity = HeldQuantity::rest_pulse;
  d.servo = strongest->servo;
  d.given = strongest->given;
  d.suggested = strongest->suggested;
  d.sigma = strongest->sigma;
  d.ratio = strongest->explained;
  d.miss_rad = -(strongest->suggested[0] - strongest->given[0]) * map.gain_rad_per_us();
  add_diagnostic(result, d);
}

}  // namespace pantilt::calib::detail
