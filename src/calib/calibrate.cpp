// calibrate(): the closed form per sweep, then (rigid) the maximum-likelihood fit of both axes,
// one angle per servo move and the corners' world positions over every frame, the servo maps
// from the recovered angles, and the uncertainties (FitCovariance with the angles eliminated,
// scaled by the reduced chi-square of the whitened residuals; covariance.cpp); (refined) the
// rigid fit again with the maps inside it; (bundle) from the rigid fit, the corners' pixels
// through the whole rig and the camera (pixel_residual.hpp).
#include "pantilt/calib/calibrate.hpp"

#include <ceres/ceres.h>
#include <ceres/line_manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <optional>

#include "cost_functions.hpp"
#include "covariance.hpp"
#include "internal.hpp"
#include "noise_components.hpp"
#include "pixel_residual.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib {

const char* to_string(Method method) {
  switch (method) {
    case Method::linear: return "linear";
    case Method::joint: return "joint";
    case Method::rigid: return "rigid";
    case Method::refined: return "refined";
    case Method::bundle: return "bundle";
  }
  return "?";
}

Method method_from_string(const std::string& name) {
  if (name == "linear") return Method::linear;
  if (name == "joint") return Method::joint;
  if (name == "rigid") return Method::rigid;
  if (name == "refined") return Method::refined;
  if (name == "bundle") return Method::bundle;
  throw InputError("unknown calibration method '" + name + "': use rigid, refined, bundle, joint or linear");
}

namespace {

using detail::Line;

/// The board's corners in the world, by (station, row, col).
using WorldCorners = std::map<std::array<int, 3>, Eigen::Vector3d>;

std::vector<int> with_rest(int rest, const std::vector<int>& sweep) {
  std::vector<int> frames{rest};
  frames.insert(frames.end(), sweep.begin(), sweep.end());
  return frames;
}

/// What tells the two joints apart in the input: each frame's pulse for this servo and where
/// it arrived from past left-out frames, its nominal map, and the frames of its own sweep.
struct JointView {
  double Frame::*pulse_us;
  std::optional<double> Frame::*from_us;
  const ServoMap* nominal;
  const std::vector<int>* sweep;
};

std::array<JointView, 2> joint_views(const Input& input, const SweepSplit& sweeps) {
  return {{{&Frame::pan_us, &Frame::pan_from_us, &input.rig.pan_servo, &sweeps.pan},
           {&Frame::tilt_us, &Frame::tilt_from_us, &input.rig.tilt_servo, &sweeps.tilt}}};
}

/// Turns `line` so that a larger pulse turns positively about it (the sign convention), and
/// returns each sweep frame's turn angle about it, measured from the corners.
std::vector<double> orient_sweep(const Input& input, const JointView& joint, int rest, Line& line) {
  std::vector<double> angles = detail::turn_angles(input, *joint.sweep, rest, line);
  std::vector<double> pulses;
  for (const int k : *joint.sweep) pulses.push_back(input.frames[std::size_t(k)].*joint.pulse_us);
  detail::orient(line, angles, pulses, joint.nominal->rest_us());
  return angles;
}

/// A servo move: a run of consecutive frames with the same commanded pulse.
struct Move {
  double pulse_us = 0.0;
  double approach = 0.0;  ///< +1 arriving from below, -1 from above, 0 never moved (power-on)
  double angle_rad = 0.0;
  /// Held: the rest frame's pose (angle zero by definition), or the gauge of a station seen
  /// only away from rest (pan: its start, the map then gives the station's offset).
  bool fixed = false;
  int station = 0;  ///< of the move's first frame
  int frame = 0;    ///< the move's first frame's number (frames.csv)
  /// Left out of the servo's map: its angle is far from the map the other moves give (a
  /// mistyped pulse, a servo that did not follow; leave_off_map). It still fits the axes.
  bool off_map = false;
};

/// Each frame's move index for one servo, and the moves.
struct Moves {
  std::vector<int> of_frame;
  std::vector<Move> moves;
  /// Stations whose angles are known only up to an offset (the map fit estimates it).
  std::vector<int> offset_stations;
};

Moves moves_of(const Input& input, const JointView& joint, int rest) {
  Moves m;
  double commanded = joint.nominal->rest_us();
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    const double pulse = f.*joint.pulse_us;
    // A move at a frame left out of the input: it arrived from there.
    const std::optional<double>& moved_from = f.*joint.from_us;
    if (m.moves.empty() || pulse != commanded || moved_from) {
      const double origin = moved_from.value_or(commanded);
      Move move;
      move.pulse_us = pulse;
      move.station = f.station;
      move.frame = f.frame;
      move.approach = pulse > origin ? 1.0 : pulse < origin ? -1.0 : 0.0;
      m.moves.push_back(move);
      commanded = pulse;
    }
    m.of_frame.push_back(int(m.moves.size()) - 1);
  }
  m.moves[std::size_t(m.of_frame[std::size_t(rest)])].fixed = true;
  return m;
}

/// A servo's map as fitted to its moves' angles:
///   angle = gain y + bend(y) - offset(station),   y = pulse - rest - approach backlash / 2
/// (ServoMap: the curve bend(y) = sum_k c_k (y / scale)^(k + 2), none for a line; one offset
/// per station whose angles are known only up to one, Moves::offset_stations), by least
/// squares over the free moves (Gauss-Newton: the backlash enters through y). The number of
/// curve terms, 0 (a line) to 4, is the one with the least corrected Akaike information
/// criterion n ln(RSS / n) + 2p + 2p(p + 1) / (n - p - 1) over the moves, with at least 6
/// moves per parameter added and no curve that turns back within them. (BIC's heavier penalty
/// chose too few terms for a four-term bend, and its sigmas then ran 30 % short of the spread
/// over seeds: AICc's match it within 10 %, Calibrate.BendingMapsGainAndBendSigmas...) The
/// sigmas combine the servo's own scatter (deadband, jitter: the residuals) with the angles'
/// estimation covariance from the fit, whose off-diagonal part (errors shared through the
/// board's corners) the residuals cannot show. The moves' angles are the fit's eliminated
/// blocks from `first_angle` on; `variance_factor` scales the covariance.
///
/// A move far off the map the others give is left out of it and named (leave_off_map,
/// MoveOffMap): its pulse is not the one the servo turned by (frames.csv mistyped, a servo
/// that did not follow), and one such move would bend the map by tens of percent.
struct MoveOffMap {
  int frame = 0;
  double pulse_us = 0.0;
  double miss_rad = 0.0;   ///< its angle less the map's at its pulse
  double scale_rad = 0.0;  ///< the other moves' robust scatter about the map
};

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
};

/// Whether the servo's moves came from both sides (then its backlash is estimated).
bool ran_both_ways(const std::vector<Move>& moves) {
  double first = 0.0;
  for (const Move& m : moves) {
    if (m.fixed || m.approach == 0.0) continue;
    if (first != 0.0 && m.approach != first) return true;
    first = m.approach;
  }
  return false;
}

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

/// A move this far from the map the other moves give, in units of their robust scatter, is
/// not a servo's scatter: deadband, jitter and a bend the map leaves out stay within a few
/// (Gaussian scatter passes 5 once in 3 million moves), a pulse mistyped by 10 us is tens.
constexpr double kOffMapScatters = 8.0;

/// Leaves move `i` out of the servo's map; the next move's approach, which was taken from
/// move i's pulse, is taken from the move before it instead (the servo came from where it
/// truly was, not from the mistyped pulse).
void leave_off_map(Moves& all, std::size_t i) {
  all.moves[i].off_map = true;
  if (i == 0 || i + 1 >= all.moves.size()) return;
  Move& next = all.moves[i + 1];
  const double origin = all.moves[i - 1].pulse_us;
  if (next.approach != 0.0 && next.pulse_us != origin) next.approach = next.pulse_us > origin ? 1.0 : -1.0;
}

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

MapChoice choose_map(const Moves& all, double rest_us, bool curves) {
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
  // The curve terms the data can carry, each count weighed against the others by AICc.
  choice.line_parameters = MapModel(choice.free, rest_us, both_ways, all.offset_stations, 0, 1.0).parameters();
  const int most_terms = curves ? std::clamp(int((n - choice.line_parameters) / 6), 0, 4) : 0;
  double best_aicc = HUGE_VAL;
  for (int terms = 0; terms <= most_terms; ++terms) {
    MapModel model(choice.free, rest_us, both_ways, all.offset_stations, terms, std::max(scale_us, 1.0));
    MapSolution candidate = model.solve(gain_start);
    // A curve that turns back within the moves follows their noise, not a servo.
    if (terms > 0 && !(model.curve(candidate.x).slope_profile(candidate.x[0], low_x, high_x).least_slope > 0.0)) continue;
    const double rss = std::max(candidate.residuals.squaredNorm(), 1e-300);
    const double p = model.parameters();
    const double aicc = n * std::log(rss / n) + 2 * p + 2 * p * (p + 1) / std::max(1.0, n - p - 1);
    if (aicc < best_aicc) {
      best_aicc = aicc;
      choice.model = model;
      choice.solution = std::move(candidate);
    }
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
  std::nth_element(misses.begin(), misses.begin() + long(misses.size() / 2), misses.end());
  return std::max({misses[misses.size() / 2] / 0.6745, std::sqrt(variance / double(misses.size())), 1e-12});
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
std::optional<std::size_t> farthest_off_map(const Moves& all, const MapChoice& choice, double rest_us, bool curves,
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
    const MapChoice others = choose_map(without, rest_us, curves);
    const MoveMiss miss = miss_of(others, all.moves[candidate], rest_us, without);
    const double scatter = robust_scatter(others, angle_variances, first_angle);
    const double limit = kOffMapScatters * (all.moves[candidate].pulse_us == lowest || all.moves[candidate].pulse_us == highest ? 8.0 : 1.0);
    if (std::abs(miss.miss_rad) > limit * scatter * miss.prediction) return candidate;
  }
  return std::nullopt;
}

ServoFit fit_servo(Moves& all, double rest_us, const detail::FitCovariance& covariance,
                   const Eigen::VectorXd& angle_variances, Eigen::Index first_angle, double variance_factor,
                   bool curves) {
  // The map, and again without the move farthest off it while the others' map misses that one
  // by far: at most a fifth of the moves, and never so many that the line would lose its 4
  // spare moves.
  MapChoice choice = choose_map(all, rest_us, curves);
  const auto free_moves = int(std::count_if(all.moves.begin(), all.moves.end(), [](const Move& m) { return !m.fixed; }));
  bool still_off_map = false;
  while (const std::optional<std::size_t> off = farthest_off_map(all, choice, rest_us, curves, angle_variances, first_angle)) {
    const int left_out = free_moves - int(choice.free.size());
    if (left_out + 1 > free_moves / 5 || int(choice.free.size()) - 1 < choice.line_parameters + 4) {
      still_off_map = true;
      break;
    }
    leave_off_map(all, *off);
    choice = choose_map(all, rest_us, curves);
  }
  const bool both_ways = ran_both_ways(all.moves);
  const MapModel& model = *choice.model;
  const MapSolution& solution = choice.solution;
  const std::vector<const Move*>& free = choice.free;
  const Eigen::Index n = Eigen::Index(free.size());
  const int parameters = model.parameters();
  const Eigen::MatrixXd& a = solution.jacobian;
  const Eigen::VectorXd& x = solution.x;
  const Eigen::MatrixXd ata_inverse = (a.transpose() * a).inverse();
  const double rss = solution.residuals.squaredNorm();
  const double scatter = n > parameters ? rss / double(n - parameters) : 0.0;
  Eigen::MatrixXd a_of_all_angles = Eigen::MatrixXd::Zero(angle_variances.size(), parameters);
  double angle_variance = 0.0;  // the mean over the map's moves
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Index row = first_angle + choice.angle_row[std::size_t(i)];
    a_of_all_angles.row(row) = a.row(i);
    angle_variance += angle_variances[row] / double(n);
  }
  const double servo_variance = std::max(0.0, scatter - variance_factor * angle_variance);
  const Eigen::MatrixXd x_covariance =
      ata_inverse *
      (variance_factor * covariance.eliminated_quadratic(a_of_all_angles) + servo_variance * a.transpose() * a) *
      ata_inverse;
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
  return fit;
}

/// Tells the user of each move left out of a servo's map, and of a map the moves do not fit.
void warn_of_moves_off_map(Result& result, const char* servo, const ServoFit& fit) {
  char text[400];
  for (const MoveOffMap& m : fit.off_map) {
    std::snprintf(text, sizeof text,
                  "frame %d: its %s pulse %.6g us disagrees with the turn its corners show, %.3g deg off the map the "
                  "other %d moves give (%.0f times their scatter): left out of the %s servo's map (it still fits the "
                  "axes); check frames.csv for a mistyped pulse, or whether the servo followed",
                  m.frame, servo, m.pulse_us, rad_to_deg(std::abs(m.miss_rad)), fit.moves,
                  std::abs(m.miss_rad) / m.scale_rad, servo);
    result.warnings.emplace_back(text);
  }
  if (fit.still_off_map) {
    std::snprintf(text, sizeof text,
                  "the %s servo's map still misses a move by over %.0f times the others' scatter after %zu were left "
                  "out: the servo does not follow one map over these pulses (is it slipping, or were pulses recorded "
                  "wrongly?)",
                  servo, kOffMapScatters, fit.off_map.size());
    result.warnings.emplace_back(text);
  }
}

/// The canonical point p = o - (o.n) n of a line (o, n) and its covariance from the line's
/// 6 x 6 covariance: J = [I - n n^T, -(n o^T + (o.n) I)].
Eigen::Matrix3d point_covariance(const double* line, const Eigen::Matrix<double, 6, 6>& covariance) {
  const Eigen::Map<const Eigen::Vector3d> o(line);
  const Eigen::Map<const Eigen::Vector3d> n(line + 3);
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>() = Eigen::Matrix3d::Identity() - n * n.transpose();
  j.rightCols<3>() = -(n * o.transpose() + n.dot(o) * Eigen::Matrix3d::Identity());
  return j * covariance * j.transpose();
}

/// Residual statistics of a model over every frame: per-frame RMS (mm), the chi-square of
/// the whitened residuals, and the outliers: corners whose whitened residual exceeds the
/// threshold in units of the residuals' robust scale (their median norm over that of a 3D
/// unit normal, 1.538), so that gross outliers do not hide themselves by inflating it.
void residual_statistics(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                         const WorldCorners& world, const Options& options,
                         Result& result, double* chi_square) {
  std::vector<std::vector<double>> whitened(input.frames.size());
  std::vector<double> all;
  double sum_squares = 0.0;
  int count = 0;
  double chi2 = 0.0;
  result.frames.clear();
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    FrameResidual frame;
    frame.frame = f.frame;
    double frame_squares = 0.0;
    for (const CornerMeasurement& c : f.corners) {
      const auto found = world.find({f.station, c.row, c.col});
      if (found == world.end()) continue;
      const Eigen::Vector3d predicted = model.camera_from_world(found->second, angles[k].pan_rad, angles[k].tilt_rad);
      const Eigen::Vector3d error = c.camera_m - predicted;
      const Eigen::Vector2d seen_px = c.pixel.allFinite() ? c.pixel : model.camera.project(c.camera_m);
      frame.corner_seen_px.push_back(seen_px);
      frame.corner_residual_px.push_back(seen_px - model.camera.project(predicted));
      const double norm = (detail::whitening(input.noise, c) * error).norm();
      chi2 += norm * norm;
      whitened[k].push_back(norm);
      all.push_back(norm);
      frame.corner_mm.push_back(error.norm() * 1e3);
      frame.corner_camera_m.push_back(c.camera_m);
      frame.corner_error_m.push_back(error);
      frame_squares += error.squaredNorm();
      ++count;
    }
    frame.rms_mm = f.corners.empty() ? 0.0 : std::sqrt(frame_squares / double(f.corners.size())) * 1e3;
    sum_squares += frame_squares;
    result.frames.push_back(frame);
  }
  double scale = 1.0;
  if (options.scale_by_residuals && !all.empty()) {
    std::nth_element(all.begin(), all.begin() + long(all.size() / 2), all.end());
    scale = std::max(all[all.size() / 2] / 1.5382, 1e-12);
  }
  result.outlier_corners = 0;
  result.outlier_frames = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    FrameResidual& frame = result.frames[k];
    for (const double norm : whitened[k]) frame.outliers += norm > options.outlier_threshold_sigma * scale;
    result.outlier_corners += frame.outliers;
    if (frame.outliers * 4 > int(input.frames[k].corners.size())) ++result.outlier_frames;
  }
  result.corners_used = count;
  result.frames_used = int(input.frames.size());
  result.rms_residual_mm = count > 0 ? std::sqrt(sum_squares / count) * 1e3 : 0.0;
  if (chi_square != nullptr) *chi_square = chi2;
}

PanTiltModel model_from(const Input& input, const Line& pan, const Line& tilt, const ServoMap& pan_servo,
                         const ServoMap& tilt_servo) {
  return PanTiltModel{RotationAxis(pan.direction, pan.point), RotationAxis(tilt.direction, tilt.point), pan_servo,
                       tilt_servo, input.rig.camera};
}

WorldCorners rest_corners(const Input& input, int rest) {
  WorldCorners world;
  for (const CornerMeasurement& c : input.frames[std::size_t(rest)].corners) world[{0, c.row, c.col}] = c.camera_m;
  return world;
}

/// The closed-form (linear) or per-sweep geometric (joint) axes with the nominal servo maps,
/// angles as commanded, as the paper does.
Result calibrate_per_sweep(const Input& input, const SweepSplit& sweeps, const Options& options, Line pan, Line tilt) {
  const std::array<JointView, 2> joints = joint_views(input, sweeps);
  orient_sweep(input, joints[0], sweeps.rest, pan);
  orient_sweep(input, joints[1], sweeps.rest, tilt);
  Result result;
  result.method = options.method;
  result.noise = input.noise.kind;
  result.model = model_from(input, pan, tilt, input.rig.pan_servo, input.rig.tilt_servo);
  std::vector<JointAngles> commanded;
  for (const Frame& f : input.frames) commanded.push_back(result.model.angles_from_pulses(f.pan_us, f.tilt_us));
  residual_statistics(input, commanded, result.model, rest_corners(input, sweeps.rest), options, result, nullptr);
  const double not_estimated = std::nan("");
  result.pan = {not_estimated, not_estimated, not_estimated};
  result.tilt = {not_estimated, not_estimated, not_estimated};
  return result;
}

/// Solves a fit over the corners; throws Error naming `what` when it does not converge, unless
/// it is only a start (`must_converge` false: another fit goes on from where it stopped).
int solve(ceres::Problem& problem, const Options& options, const std::string& what, bool must_converge = true) {
  ceres::Solver::Options solver;
  // Sparse normal Cholesky (Eigen's): J^T J is small (the corners and lines are dense, the
  // angles each touch only them), and on the paper-sized problem it beat Ceres' Schur solvers,
  // whose per-cell locks cost more than the arithmetic. One thread: the evaluation is cheap
  // with the analytic Jacobian, and a second thread measured slower.
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  solver.max_num_iterations = options.max_iterations;
  // Relative changes of 1e-10 are far below the noise.
  solver.function_tolerance = 1e-10;
  solver.gradient_tolerance = 1e-10;
  solver.parameter_tolerance = 1e-10;
  solver.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  const bool stopped = summary.termination_type == ceres::NO_CONVERGENCE && !must_converge;
  if (summary.termination_type != ceres::CONVERGENCE && !stopped) {
    throw Error("the " + what + " did not converge after " + std::to_string(summary.iterations.size()) +
                " iterations: " + summary.message);
  }
  return int(summary.iterations.size());
}

/// A reduced chi-square above this (residuals 5 times their noise model) is a misfit to tell
/// the user about: well-modelled data give about 1 (1 to 2 on the presets).
constexpr double kMisfit = 25.0;

double reduced_chi_square(double chi_square, int residuals, int parameters) {
  return residuals > parameters ? chi_square / (residuals - parameters) : 0.0;
}

/// A systematic misfit, told to the user: residuals far above their noise model, or many frames
/// whose corners are outliers against the residuals' own robust scale (which a noise model
/// that is off by a factor does not fool).
void warn_of_misfit(Result& result, const char* what, const char* noise, const std::string& advice) {
  char text[240];
  if (result.reduced_chi_square > kMisfit) {
    std::snprintf(text, sizeof text, "the %s miss the calibrated model by %.1f times %s (RMS): ", what,
                  std::sqrt(result.reduced_chi_square), noise);
    result.warnings.push_back(text + advice);
  } else if (result.outlier_frames * 5 > result.frames_used) {
    std::snprintf(text, sizeof text,
                  "%d of %d frames have over a quarter of their %s far off the calibrated model (a systematic misfit, "
                  "not noise): ",
                  result.outlier_frames, result.frames_used, what);
    result.warnings.push_back(text + advice);
  }
}

/// The reduced chi-square of the whitened residuals (1 when switched off or undetermined).
double variance_factor(const Options& options, double chi_square, int residuals, int parameters) {
  return options.scale_by_residuals && residuals > parameters ? chi_square / (residuals - parameters) : 1.0;
}

/// A line's direction (deg) and canonical point (mm) 1-sigma. Corners with their own
/// covariances (PnP) share each frame's pose error, which those covariances leave out: their
/// lines take the frame-clustered sandwich covariance (`row_frame`: each residual row's
/// frame), which needs no model of that correlation; otherwise the model-based covariance
/// scaled by the reduced chi-square.
void line_uncertainty(const detail::FitCovariance& covariance, const double* line, double variance_factor,
                      bool frame_correlated, const std::vector<int>& row_frame, JointUncertainty& uncertainty) {
  const Eigen::Matrix<double, 6, 6> scaled = frame_correlated ? covariance.kept_block_clustered(line, row_frame)
                                                              : covariance.kept_block(line) * variance_factor;
  uncertainty.direction_deg = rad_to_deg(std::sqrt(scaled.bottomRightCorner<3, 3>().trace()));
  uncertainty.point_mm = std::sqrt(point_covariance(line, scaled).trace()) * 1e3;
}

/// A servo's map as the refinement starts it (the rigid fit's: gain, backlash, the curve the
/// data chose), whether its backlash is estimated, its own angle scatter (the sigma of
/// ServoMapResidual), and the moves the rigid fit left out of the map (their indices).
struct ServoPrior {
  double gain = 0.0;
  double backlash_us = 0.0;
  bool backlash = false;
  ServoCurve curve;
  double sigma_rad = 0.0;
  std::vector<std::size_t> off_map;
};

/// A line's parameter block (origin, unit direction) on ceres::LineManifold<3>.
void add_line(ceres::Problem& problem, double* line, const Line& start) {
  Eigen::Vector3d::Map(line) = start.point;
  Eigen::Vector3d::Map(line + 3) = start.direction.normalized();
  problem.AddParameterBlock(line, 6, new ceres::LineManifold<3>);
}

/// One joint's unknowns in the rigid fit: its line, one angle per servo move, and (the
/// refinement) its map's parameters.
struct JointFit {
  JointView view;
  Moves moves;
  double line[6] = {};
  double servo[2] = {0.0, 0.0};  ///< the refinement's map: gain rad/us, backlash us
  std::vector<double> curve = {};  ///< and its curve's coefficients (rad)

  double& angle_of_frame(std::size_t k) { return moves.moves[std::size_t(moves.of_frame[k])].angle_rad; }
  double rest_us() const { return view.nominal->rest_us(); }
  /// The line as solved, normalised.
  Line solved_line() const {
    return {Eigen::Map<const Eigen::Vector3d>(line + 3).normalized(), Eigen::Map<const Eigen::Vector3d>(line)};
  }
};

/// The start of a joint: the closed-form line, oriented; each move's angle from the frames'
/// measured turn (its sweep's frames) or the nominal map (mixed frames).
void start_joint(const Input& input, int rest, Line start, ceres::Problem& problem, JointFit& joint) {
  const std::vector<double> sweep_angles = orient_sweep(input, joint.view, rest, start);
  joint.moves = moves_of(input, joint.view, rest);
  for (Move& m : joint.moves.moves) m.angle_rad = m.fixed ? 0.0 : joint.view.nominal->angle_rad(m.pulse_us);
  const std::vector<int>& sweep = *joint.view.sweep;
  for (std::size_t i = 0; i < sweep.size(); ++i) {
    Move& m = joint.moves.moves[std::size_t(joint.moves.of_frame[std::size_t(sweep[i])])];
    if (!m.fixed) m.angle_rad = sweep_angles[i];
  }
  add_line(problem, joint.line, start);
}

/// Ties each free move's angle to the joint's map (ServoMapResidual), but the moves the rigid
/// fit left out of it; returns the map's blocks that are estimated (the gain, the backlash
/// when it is, the curve's).
std::vector<double*> add_servo_map(ceres::Problem& problem, const ServoPrior& prior, JointFit& joint,
                                   std::vector<int>& row_frame) {
  joint.servo[0] = prior.gain;
  joint.servo[1] = prior.backlash_us;
  joint.curve = prior.curve.coefficients_rad;
  for (const std::size_t i : prior.off_map) leave_off_map(joint.moves, i);
  const int terms = int(joint.curve.size());
  for (Move& m : joint.moves.moves) {
    if (m.fixed || m.off_map) continue;
    std::vector<double*> blocks{&m.angle_rad, &joint.servo[0], &joint.servo[1]};
    if (terms > 0) blocks.push_back(joint.curve.data());
    problem.AddResidualBlock(detail::ServoMapResidual::Create(m.pulse_us - joint.rest_us(), m.approach, prior.sigma_rad,
                                                              prior.curve.scale_us, terms),
                             nullptr, blocks);
    row_frame.push_back(-1);
  }
  std::vector<double*> estimated{&joint.servo[0]};
  if (prior.backlash) {
    estimated.push_back(&joint.servo[1]);
  } else {
    problem.SetParameterBlockConstant(&joint.servo[1]);
  }
  if (terms > 0) estimated.push_back(joint.curve.data());
  return estimated;
}

/// The corners of every station but the rest frame's in the world, where its frames saw them
/// (each corner from the first frame that has it) turned back through the joints' start: the
/// start lines and angles.
void add_station_corners(const Input& input, std::array<JointFit, 2>& joints, WorldCorners& world) {
  const PanTiltModel start = model_from(input, joints[0].solved_line(), joints[1].solved_line(), input.rig.pan_servo,
                                        input.rig.tilt_servo);
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    if (f.station == 0) continue;
    const Eigen::Isometry3d world_T_camera = start.world_T_camera(joints[0].angle_of_frame(k), joints[1].angle_of_frame(k));
    for (const CornerMeasurement& c : f.corners) world.emplace(std::array<int, 3>{f.station, c.row, c.col}, world_T_camera * c.camera_m);
  }
}

/// Gauge of a station seen only away from rest: its board turned about the pan axis and all
/// its pan angles turned back give the same corners, so one of its pan moves is held at its
/// start, and the map fit estimates the station's offset where its pulses overlap the
/// others'. A station whose first pan move it shares with another station is tied already.
void hold_station_gauges(const Input& input, Moves& pan) {
  std::map<int, std::size_t> first_frame;
  for (std::size_t k = 0; k < input.frames.size(); ++k) first_frame.emplace(input.frames[k].station, k);
  for (const auto& [station, k] : first_frame) {
    if (station == 0) continue;
    const int move = pan.of_frame[k];
    bool shared = false;
    for (std::size_t i = 0; i < input.frames.size(); ++i) {
      shared = shared || (pan.of_frame[i] == move && input.frames[i].station != station);
    }
    if (shared) continue;
    pan.moves[std::size_t(move)].fixed = true;
    pan.offset_stations.push_back(station);
  }
}

/// Gauge: the rest frame is the world, so its angles are zero by definition.
void hold_rest_angles(ceres::Problem& problem, std::array<JointFit, 2>& joints) {
  for (JointFit& joint : joints) {
    for (Move& m : joint.moves.moves) {
      if (m.fixed && problem.HasParameterBlock(&m.angle_rad)) problem.SetParameterBlockConstant(&m.angle_rad);
    }
  }
}

/// Every free move angle, pan's then tilt's (the covariance's eliminated blocks), and where
/// each joint's begin.
std::vector<double*> free_angles_of(std::array<JointFit, 2>& joints, std::array<Eigen::Index, 2>& first_angle) {
  std::vector<double*> free_angles;
  for (std::size_t j = 0; j < 2; ++j) {
    first_angle[j] = Eigen::Index(free_angles.size());
    for (Move& m : joints[j].moves.moves) {
      if (!m.fixed) free_angles.push_back(&m.angle_rad);
    }
  }
  return free_angles;
}

/// The sign convention on the solved angles: a larger pulse turns positively about the line.
void orient_moves(Line& line, Moves& moves, double rest_us) {
  double slope = 0.0;
  for (const Move& m : moves.moves) slope += m.fixed ? 0.0 : m.angle_rad * (m.pulse_us - rest_us);
  if (slope < 0.0) {
    line.direction = -line.direction;
    for (Move& m : moves.moves) m.angle_rad = -m.angle_rad;
  }
}

/// Both solved lines, with their moves' angles, in the sign convention.
std::array<Line, 2> oriented_lines(std::array<JointFit, 2>& joints) {
  std::array<Line, 2> lines;
  for (std::size_t j = 0; j < 2; ++j) {
    lines[j] = joints[j].solved_line();
    orient_moves(lines[j], joints[j].moves, joints[j].rest_us());
  }
  return lines;
}

/// The pulses a servo was calibrated over: the lowest and highest of every frame's.
std::pair<double, double> calibrated_range(const Input& input, double Frame::*pulse_us) {
  double low = HUGE_VAL;
  double high = -HUGE_VAL;
  for (const Frame& f : input.frames) {
    low = std::min(low, f.*pulse_us);
    high = std::max(high, f.*pulse_us);
  }
  return {low, high};
}

/// A servo's map from its nominal one (rest, limits), a gain, a backlash and a curve over the
/// pulses it was calibrated over; a backlash estimate below zero is noise about none (the
/// servo model has no negative play).
ServoMap servo_map(const Input& input, const JointView& joint, double gain, double backlash_us, const ServoCurve& curve) {
  const ServoMap& nominal = *joint.nominal;
  const auto [low, high] = calibrated_range(input, joint.pulse_us);
  return ServoMap(nominal.rest_us(), gain, nominal.min_us(), nominal.max_us(), std::max(0.0, backlash_us))
      .with_calibrated_range(low, high)
      .with_curve(curve);
}

/// The map's bend where it is largest (ServoMap::bend_extreme) and its 1-sigma from the
/// curve coefficients' covariance, deg, into the joint's uncertainty (0 for a line).
void bend_uncertainty(const ServoMap& map, const Eigen::MatrixXd& curve_covariance, JointUncertainty& uncertainty) {
  const ServoCurve& curve = map.curve();
  if (curve.empty()) return;
  const auto [at_us, bend_rad] = map.bend_extreme();
  // The bend is linear in the coefficients: its gradient is the curve's terms there.
  Eigen::VectorXd gradient(Eigen::Index(curve.coefficients_rad.size()));
  for (Eigen::Index k = 0; k < gradient.size(); ++k) {
    gradient[k] = std::pow((at_us - map.rest_us()) / curve.scale_us, double(k + 2));
  }
  uncertainty.bend_deg = rad_to_deg(bend_rad);
  uncertainty.bend_sigma_deg = rad_to_deg(std::sqrt(gradient.dot(curve_covariance * gradient)));
}

/// The rigid fit and what a refinement would start its servo maps from.
struct RigidFit {
  Result result;
  std::array<ServoPrior, 2> servo_priors;
  /// Each joint's moves with their solved angles, oriented (a bundle fit starts from them),
  /// and the corners' solved world positions.
  std::array<Moves, 2> moves;
  WorldCorners world;
  /// A learned noise model's residual rows (each corner's across, across, along its ray), for
  /// the next estimate of its components.
  std::vector<detail::ComponentRow> component_rows;
};

/// The rigid fit over every frame (both axes, an angle per servo move, the corners' world
/// positions). With `refine`, the refinement: each move's angle is also tied to its servo's
/// map, and the maps are fitted with everything else instead of afterwards.
RigidFit calibrate_rigid(const Input& input, const SweepSplit& sweeps, const Options& options,
                         const std::array<Line, 2>& starts, const std::optional<std::array<ServoPrior, 2>>& refine,
                         bool as_start = false, const RigidFit* warm = nullptr) {
  // One robust loss for every corner, owned here (Ceres would otherwise own one per block).
  ceres::CauchyLoss loss(options.robust_scale_sigma > 0 ? options.robust_scale_sigma : 1.0);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);

  // 1. The unknowns' starts: both lines, the moves' angles, the corners where the rest frame
  // saw them.
  const std::array<JointView, 2> views = joint_views(input, sweeps);
  std::array<JointFit, 2> joints{JointFit{views[0], {}}, JointFit{views[1], {}}};
  for (std::size_t j = 0; j < 2; ++j) start_joint(input, sweeps.rest, starts[j], problem, joints[j]);
  WorldCorners world = rest_corners(input, sweeps.rest);
  add_station_corners(input, joints, world);
  if (warm != nullptr) {
    // From an earlier fit of the same input (other weights): its lines, angles and corners.
    const std::array<const RotationAxis*, 2> axes{&warm->result.model.pan_axis, &warm->result.model.tilt_axis};
    for (std::size_t j = 0; j < 2; ++j) {
      Eigen::Vector3d::Map(joints[j].line) = axes[j]->point();
      Eigen::Vector3d::Map(joints[j].line + 3) = axes[j]->direction();
      for (std::size_t i = 0; i < joints[j].moves.moves.size(); ++i) {
        joints[j].moves.moves[i].angle_rad = warm->moves[j].moves[i].angle_rad;
      }
    }
    world = warm->world;
  }
  // The refinement's maps tie every station's angles; the rigid fit holds a gauge per station.
  if (!refine) hold_station_gauges(input, joints[0].moves);

  // 2. The residuals: every corner of every frame through the full model; the refinement's
  // servo maps.
  std::vector<int> row_frame;  // each residual row's frame (-1: not a corner's)
  bool frame_correlated = false;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const auto found = world.find({input.frames[k].station, c.row, c.col});
      if (found == world.end()) continue;
      row_frame.insert(row_frame.end(), 3, int(k));
      frame_correlated = frame_correlated || !c.covariance_m2.isZero();
      problem.AddResidualBlock(detail::RigidCornerResidual::Create(c.camera_m, detail::whitening(input.noise, c)),
                               options.robust_scale_sigma > 0 ? &loss : nullptr, joints[0].line, joints[1].line,
                               &joints[0].angle_of_frame(k), &joints[1].angle_of_frame(k), found->second.data());
    }
  }
  std::vector<double*> servo_blocks;
  if (refine) {
    for (std::size_t j = 0; j < 2; ++j) {
      const std::vector<double*> blocks = add_servo_map(problem, (*refine)[j], joints[j], row_frame);
      servo_blocks.insert(servo_blocks.end(), blocks.begin(), blocks.end());
    }
  }
  // Gauge: the rest frame is the world, so its angles are zero by definition.
  hold_rest_angles(problem, joints);

  // 3. The solution.
  const int iterations = solve(problem, options, "rigid fit", !as_start);

  // 4. Uncertainty from the Jacobian at the solution (covariance.hpp), later scaled by the
  // reduced chi-square of the whitened residuals, so that a noise model that is right up to a
  // factor still gives honest sigmas.
  std::array<Eigen::Index, 2> first_angle{0, 0};
  const std::vector<double*> free_angles = free_angles_of(joints, first_angle);
  std::vector<double*> kept{joints[0].line, joints[1].line};
  for (auto& [key, corner] : world) kept.push_back(corner.data());
  kept.insert(kept.end(), servo_blocks.begin(), servo_blocks.end());
  const detail::FitCovariance covariance(problem, free_angles, kept);
  const Eigen::VectorXd angle_variances = covariance.eliminated_variances();

  // 5. The model and its residuals; the servo maps come last (they need the reduced
  // chi-square), and the residuals do not use them.
  const std::array<Line, 2> lines = oriented_lines(joints);
  RigidFit fit;
  Result& result = fit.result;
  result.method = refine ? Method::refined : Method::rigid;
  result.iterations = iterations;
  result.model = model_from(input, lines[0], lines[1], input.rig.pan_servo, input.rig.tilt_servo);
  std::vector<JointAngles> angles;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    angles.push_back({joints[0].angle_of_frame(k), joints[1].angle_of_frame(k)});
  }
  double chi_square = 0.0;
  residual_statistics(input, angles, result.model, world, options, result, &chi_square);
  int servo_parameters = 0;
  for (double* block : servo_blocks) servo_parameters += problem.ParameterBlockSize(block);
  const int parameters = 8 + 3 * int(world.size()) + int(free_angles.size()) + servo_parameters;
  const double factor = variance_factor(options, chi_square, 3 * result.corners_used, parameters);
  result.reduced_chi_square = reduced_chi_square(chi_square, 3 * result.corners_used, parameters);
  warn_of_misfit(result, "3D corners", "their noise model",
                 "the camera's intrinsics (rig.yaml, --camera-file), the board's size or the noise model (--noise, "
                 "--pixel-sigma) may be wrong; with images, --method bundle --intrinsics refine fits the camera too");
  line_uncertainty(covariance, joints[0].line, factor, frame_correlated, row_frame, result.pan);
  line_uncertainty(covariance, joints[1].line, factor, frame_correlated, row_frame, result.tilt);
  result.noise = input.noise.kind;
  if (input.noise.kind == NoiseModel::Kind::learned && !frame_correlated) {
    // The corners' residual rows in the order their blocks were added (before any servo's).
    const Eigen::VectorXd leverages = covariance.row_leverages();
    Eigen::Index row = 0;
    for (std::size_t k = 0; k < input.frames.size(); ++k) {
      for (const CornerMeasurement& c : input.frames[k].corners) {
        const auto found = world.find({input.frames[k].station, c.row, c.col});
        if (found == world.end()) continue;
        const Eigen::Vector3d error = c.camera_m - result.model.camera_from_world(found->second, angles[k].pan_rad, angles[k].tilt_rad);
        detail::add_corner_rows(c.camera_m, error, input.noise.fx_px, leverages.data() + row, fit.component_rows);
        row += 3;
      }
    }
  }

  // 6. The servo maps: fitted to the recovered angles (rigid), or as the refinement solved them.
  const std::array<ServoMap*, 2> maps{&result.model.pan_servo, &result.model.tilt_servo};
  const std::array<JointUncertainty*, 2> uncertainties{&result.pan, &result.tilt};
  for (std::size_t j = 0; j < 2; ++j) {
    JointFit& joint = joints[j];
    const ServoFit servo =
        fit_servo(joint.moves, joint.rest_us(), covariance, angle_variances, first_angle[j], factor, options.servo_curves);
    result.servo_samples[j] = servo.samples;
    warn_of_moves_off_map(result, j == 0 ? "pan" : "tilt", servo);
    fit.servo_priors[j] = {servo.gain, servo.backlash_us, servo.both_ways, servo.curve, std::sqrt(servo.servo_variance), {}};
    for (std::size_t i = 0; i < joint.moves.moves.size(); ++i) {
      if (joint.moves.moves[i].off_map) fit.servo_priors[j].off_map.push_back(i);
    }
    if (!refine) {
      *maps[j] = servo_map(input, joint.view, servo.gain, servo.backlash_us, servo.curve);
      uncertainties[j]->gain_pct = 100 * servo.gain_sigma / servo.gain;
      bend_uncertainty(*maps[j], servo.curve_covariance, *uncertainties[j]);
    } else {
      const double gain = joint.servo[0];
      ServoCurve curve = (*refine)[j].curve;
      curve.coefficients_rad = joint.curve;
      *maps[j] = servo_map(input, joint.view, gain, (*refine)[j].backlash ? joint.servo[1] : 0.0, curve);
      uncertainties[j]->gain_pct = 100 * std::sqrt(covariance.kept_block(&joint.servo[0])(0, 0) * factor) / gain;
      if (!curve.empty()) bend_uncertainty(*maps[j], covariance.kept_block(joint.curve.data()) * factor, *uncertainties[j]);
    }
    fit.moves[j] = joint.moves;
  }
  fit.world = world;
  return fit;
}

/// The rigid motion taking the board's corners (row, col) onto their measured positions
/// (Umeyama, no scale), as angle-axis and translation.
std::array<double, 6> board_pose(const Checkerboard& board, const std::vector<std::pair<Eigen::Vector2i, Eigen::Vector3d>>& corners) {
  Eigen::Matrix3Xd model(3, Eigen::Index(corners.size()));
  Eigen::Matrix3Xd measured(3, Eigen::Index(corners.size()));
  for (std::size_t i = 0; i < corners.size(); ++i) {
    model.col(Eigen::Index(i)) = board.corner_m(corners[i].first[0], corners[i].first[1]);
    measured.col(Eigen::Index(i)) = corners[i].second;
  }
  const Eigen::Matrix4d world_T_board = Eigen::umeyama(model, measured, false);
  const Eigen::AngleAxisd rotation(Eigen::Matrix3d(world_T_board.topLeftCorner<3, 3>()));
  const Eigen::Vector3d w = rotation.angle() * rotation.axis();
  return {w.x(), w.y(), w.z(), world_T_board(0, 3), world_T_board(1, 3), world_T_board(2, 3)};
}

/// Each station's board pose in the world from its corners' world positions (the rigid
/// fit's), and station 0's from the rest frame's measured corners, which define the world.
std::map<int, std::array<double, 6>> board_poses(const Input& input, const WorldCorners& world, int rest) {
  std::map<int, std::vector<std::pair<Eigen::Vector2i, Eigen::Vector3d>>> corners;  // (row, col), world
  for (const auto& [key, x] : world) corners[key[0]].emplace_back(Eigen::Vector2i(key[1], key[2]), x);
  corners[0].clear();
  for (const CornerMeasurement& c : input.frames[std::size_t(rest)].corners) {
    corners[0].emplace_back(Eigen::Vector2i(c.row, c.col), c.camera_m);
  }
  std::map<int, std::array<double, 6>> poses;
  for (const auto& [station, seen] : corners) poses[station] = board_pose(input.rig.board, seen);
  return poses;
}

/// W with W^T W = C^-1 for a corner's pixel covariance C: its own (CornerMeasurement), or the
/// detector's noise on each axis; a learned model's pixel sigma (NoiseComponents::lateral_px)
/// scales either: the own covariances are shaped to the input's pixel sigma, on average.
Eigen::Matrix2d pixel_whitening(const CornerMeasurement& c, const NoiseModel& noise) {
  const double scale = noise.kind == NoiseModel::Kind::learned ? noise.pixel_sigma_px / noise.learned.lateral_px : 1.0;
  if (c.pixel_covariance_px2.isZero()) return scale * Eigen::Matrix2d::Identity() / noise.pixel_sigma_px;
  return scale * c.pixel_covariance_px2.llt().matrixL().solve(Eigen::Matrix2d::Identity());
}

/// The bundle fit and what a refit with other weights starts from.
struct BundleFit {
  Result result;
  std::array<Moves, 2> moves;
  std::array<std::array<double, 6>, 2> lines{};
  std::map<int, std::array<double, 6>> boards;
  std::array<double, 9> camera{};
  /// A learned noise model's residual rows: each corner's two pixel rows (px, whitened by the
  /// shape of its own covariance), and its depth's (m).
  std::vector<detail::ComponentRow> component_rows;
};

/// The bundle fit (calibrate.hpp), started from the rigid fit's lines and angles (or from an
/// earlier bundle fit's solution, `warm`): every corner's pixel through the full model and the
/// camera, weighed by `noise`.
BundleFit calibrate_bundle(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid,
                           const NoiseModel& noise, const BundleFit* warm = nullptr) {
  for (const Frame& f : input.frames) {
    for (const CornerMeasurement& c : f.corners) {
      if (!c.pixel.allFinite()) {
        throw InputError("frame " + std::to_string(f.frame) + ": corner (" + std::to_string(c.row) + ", " +
                         std::to_string(c.col) +
                         ") has no pixel; the bundle method fits the corners' pixels, which datasets with images "
                         "give (corners.csv holds 3D corners only: use rigid or refined)");
      }
    }
  }
  ceres::CauchyLoss loss(options.robust_scale_sigma > 0 ? options.robust_scale_sigma : 1.0);
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);

  // 1. The starts: the rigid fit's lines and angles, the board where the rest frame saw it
  // (another station's where the rigid fit put its corners), the given camera.
  const std::array<JointView, 2> views = joint_views(input, sweeps);
  std::array<JointFit, 2> joints{JointFit{views[0], rigid.moves[0]}, JointFit{views[1], rigid.moves[1]}};
  const std::array<const RotationAxis*, 2> axes{&rigid.result.model.pan_axis, &rigid.result.model.tilt_axis};
  for (std::size_t j = 0; j < 2; ++j) add_line(problem, joints[j].line, {axes[j]->direction(), axes[j]->point()});
  std::map<int, std::array<double, 6>> boards = board_poses(input, rigid.world, sweeps.rest);
  const PinholeCamera& given = input.rig.camera;
  std::array<double, 9> camera{given.fx, given.fy, given.cx, given.cy, given.distortion[0], given.distortion[1],
                               given.distortion[2], given.distortion[3], given.distortion[4]};
  if (warm != nullptr) {
    for (std::size_t j = 0; j < 2; ++j) {
      joints[j].moves = warm->moves[j];
      std::copy(warm->lines[j].begin(), warm->lines[j].end(), joints[j].line);
    }
    boards = warm->boards;
    camera = warm->camera;
  }

  // 2. Every corner's pixel, whitened by its own covariance (or the detector's noise), and
  // its depth where measured.
  int pixels = 0;
  int depths = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const Eigen::Vector3d corner_board_m = input.rig.board.corner_m(c.row, c.col);
      problem.AddResidualBlock(detail::PixelResidual::Create(c.pixel, corner_board_m, pixel_whitening(c, noise)),
                               options.robust_scale_sigma > 0 ? &loss : nullptr, joints[0].line, joints[1].line,
                               &joints[0].angle_of_frame(k), &joints[1].angle_of_frame(k),
                               boards.at(input.frames[k].station).data(), camera.data());
      ++pixels;
      if (std::isfinite(c.depth_m)) {
        problem.AddResidualBlock(
            detail::DepthResidual::Create(c.depth_m, corner_board_m, noise.depth_sigma_m(c.depth_m)),
            options.robust_scale_sigma > 0 ? &loss : nullptr, joints[0].line, joints[1].line,
            &joints[0].angle_of_frame(k), &joints[1].angle_of_frame(k), boards.at(input.frames[k].station).data());
        ++depths;
      }
    }
  }
  // Gauge: the rest frame's angles are zero by definition. The board's known squares fix the
  // scale, so the camera can be refined with the rest.
  hold_rest_angles(problem, joints);
  int camera_dof = 0;
  if (options.intrinsics == Intrinsics::fixed) {
    problem.SetParameterBlockConstant(camera.data());
  } else if (options.refine_k3) {
    camera_dof = 9;
  } else {
    problem.SetManifold(camera.data(), new ceres::SubsetManifold(9, {8}));
    camera_dof = 8;
  }

  // 3. The solution, and its covariance with the angles eliminated.
  int iterations = 0;
  try {
    iterations = solve(problem, options, "bundle fit");
  } catch (const Error& e) {
    if (camera_dof > 0) throw;
    // Intrinsics that do not fit the images keep the pixel fit crawling (a 5 % wrong fx: 100
    // iterations for 5 % of the cost); the rigid fit it started from converged, and says so.
    Result fallback = rigid.result;
    fallback.warnings.push_back(std::string(e.what()) +
                                "; with the camera held, intrinsics that do not fit the images (rig.yaml's, "
                                "--camera-file's) keep it from converging, so this is the rigid fit's result (3D "
                                "corners): try --intrinsics refine");
    BundleFit fit;
    fit.result = fallback;
    return fit;
  }
  std::array<Eigen::Index, 2> first_angle{0, 0};
  const std::vector<double*> free_angles = free_angles_of(joints, first_angle);
  std::vector<double*> kept{joints[0].line, joints[1].line};
  for (auto& [station, board] : boards) kept.push_back(board.data());
  if (camera_dof > 0) kept.push_back(camera.data());
  const detail::FitCovariance covariance(problem, free_angles, kept);
  const Eigen::VectorXd angle_variances = covariance.eliminated_variances();

  // 4. The model, its pixel and 3D residuals.
  const std::array<Line, 2> lines = oriented_lines(joints);
  BundleFit fit;
  Result& result = fit.result;
  result.method = Method::bundle;
  result.noise = noise.kind;
  result.iterations = rigid.result.iterations + iterations;
  result.model = model_from(input, lines[0], lines[1], input.rig.pan_servo, input.rig.tilt_servo);
  PinholeCamera& solved = result.model.camera;
  solved.fx = camera[0];
  solved.fy = camera[1];
  solved.cx = camera[2];
  solved.cy = camera[3];
  std::copy(camera.begin() + 4, camera.end(), solved.distortion.begin());
  WorldCorners world;
  for (const auto& [station, board] : boards) {
    const Eigen::Vector3d w(board[0], board[1], board[2]);
    Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();
    world_T_board.translation() = Eigen::Vector3d(board[3], board[4], board[5]);
    if (w.norm() > 0.0) world_T_board.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    for (int row = 0; row < input.rig.board.rows; ++row) {
      for (int col = 0; col < input.rig.board.cols; ++col) {
        world[{station, row, col}] = world_T_board * input.rig.board.corner_m(row, col);
      }
    }
  }
  // A learned model's rows, in the order their blocks were added: the pixel's two (their
  // variance lateral_px^2 once whitened by their covariance's shape), the depth's
  // (depth_m^2 + z^4 depth_per_m2^2).
  const bool learning = noise.kind == NoiseModel::Kind::learned && options.learn_noise;
  const Eigen::VectorXd leverages = learning ? covariance.row_leverages() : Eigen::VectorXd();
  Eigen::Index row = 0;
  std::vector<JointAngles> angles;
  double chi_square = 0.0;
  double squares_px = 0.0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    angles.push_back({joints[0].angle_of_frame(k), joints[1].angle_of_frame(k)});
    for (const CornerMeasurement& c : input.frames[k].corners) {
      const Eigen::Vector3d seen = result.model.camera_from_world(world.at({input.frames[k].station, c.row, c.col}), angles.back().pan_rad,
                                                                   angles.back().tilt_rad);
      const Eigen::Vector2d miss_px = solved.project(seen) - c.pixel;
      squares_px += miss_px.squaredNorm();
      const Eigen::Vector2d whitened = pixel_whitening(c, noise) * miss_px;
      chi_square += whitened.squaredNorm();
      if (learning) {
        for (int axis = 0; axis < 2; ++axis) {
          const double squared_px2 = std::pow(whitened[axis] * noise.learned.lateral_px, 2);
          fit.component_rows.push_back({{1.0, 0.0, 0.0, 0.0}, squared_px2, leverages[row++]});
        }
      }
      if (!std::isfinite(c.depth_m)) continue;
      const double miss_m = seen.z() - c.depth_m;
      chi_square += std::pow(miss_m / noise.depth_sigma_m(c.depth_m), 2);
      if (learning) {
        fit.component_rows.push_back({{0.0, 0.0, 1.0, std::pow(c.depth_m, 4)}, miss_m * miss_m, leverages[row++]});
      }
    }
  }
  residual_statistics(input, angles, result.model, world, options, result, nullptr);
  result.rms_residual_px = std::sqrt(squares_px / pixels);
  const int parameters = 8 + 6 * int(boards.size()) + camera_dof + int(free_angles.size());
  const double factor = variance_factor(options, chi_square, 2 * pixels + depths, parameters);
  result.reduced_chi_square = reduced_chi_square(chi_square, 2 * pixels + depths, parameters);
  warn_of_misfit(result, depths > 0 ? "corners' pixels and depths" : "corners' pixels", "the detector's noise (--pixel-sigma)",
                 camera_dof == 0 ? "the camera's intrinsics may not fit these images: try --intrinsics refine"
                                 : "the board's size, the detection or the noise model may be wrong");
  line_uncertainty(covariance, joints[0].line, factor, false, {}, result.pan);
  line_uncertainty(covariance, joints[1].line, factor, false, {}, result.tilt);

  // 5. The servo maps from the angles, as the rigid fit's; the camera's sigmas.
  const std::array<ServoMap*, 2> maps{&result.model.pan_servo, &result.model.tilt_servo};
  const std::array<JointUncertainty*, 2> uncertainties{&result.pan, &result.tilt};
  for (std::size_t j = 0; j < 2; ++j) {
    const ServoFit servo =
        fit_servo(joints[j].moves, joints[j].rest_us(), covariance, angle_variances, first_angle[j], factor,
                  options.servo_curves);
    result.servo_samples[j] = servo.samples;
    warn_of_moves_off_map(result, j == 0 ? "pan" : "tilt", servo);
    *maps[j] = servo_map(input, joints[j].view, servo.gain, servo.backlash_us, servo.curve);
    uncertainties[j]->gain_pct = 100 * servo.gain_sigma / servo.gain;
    bend_uncertainty(*maps[j], servo.curve_covariance, *uncertainties[j]);
  }
  if (camera_dof > 0) {
    const Eigen::VectorXd sigma = (covariance.kept_block(camera.data()).diagonal() * factor).cwiseSqrt();
    result.camera = CameraUncertainty{sigma[0], sigma[1], sigma[2], sigma[3], {sigma[4], sigma[5], sigma[6], sigma[7], sigma[8]}};
  }
  for (std::size_t j = 0; j < 2; ++j) {
    fit.moves[j] = joints[j].moves;
    std::copy(joints[j].line, joints[j].line + 6, fit.lines[j].begin());
  }
  fit.boards = boards;
  fit.camera = camera;
  return fit;
}

/// The per-sweep methods' maps with the pulses they were fitted over (every frame's, each
/// servo; the other methods' maps have them from servo_map).
Result with_calibrated_ranges(const Input& input, Result result) {
  for (const auto& [map, pulse] : {std::pair{&result.model.pan_servo, &Frame::pan_us}, std::pair{&result.model.tilt_servo, &Frame::tilt_us}}) {
    const auto [low, high] = calibrated_range(input, pulse);
    *map = map->with_calibrated_range(low, high);
  }
  return result;
}

/// The sweeps' frames of one station (the rest frame is station 0's).
SweepSplit of_station(const Input& input, const SweepSplit& sweeps, int station) {
  const auto keep = [&](const std::vector<int>& frames) {
    std::vector<int> kept;
    for (const int k : frames) {
      if (input.frames[std::size_t(k)].station == station) kept.push_back(k);
    }
    return kept;
  };
  return {sweeps.rest, keep(sweeps.pan), keep(sweeps.tilt), keep(sweeps.mixed)};
}

/// Variance component estimation around a fit (a RigidFit or BundleFit, with its
/// component_rows): estimate the components from the fit's rows from `current` (none below
/// `floor`), fit again with them (`refit(components, fit)` replaces the fit; false: it could
/// not, keep the last), until the rows' variances move by under 5 % (twice, as a rule; at
/// most 4 fits). Returns the last estimate; `fit` is the last fit, weighed by the estimate
/// before it.
template <typename Fit, typename Refit>
NoiseEstimate learn_components(Fit& fit, detail::Variances current, const detail::Variances& floor, Refit refit) {
  for (int fits = 1;; ++fits) {
    const detail::ComponentEstimate next = detail::estimate_components(fit.component_rows, current, floor);
    const double change = detail::largest_variance_change(fit.component_rows, current, next.variances);
    current = next.variances;
    const NoiseEstimate estimate{detail::components_of(current), detail::component_sigmas(next), fits};
    if ((change < 0.05 && fits > 1) || fits == 4 || !refit(estimate.components, fit)) return estimate;
  }
}

/// The pixel noise of a dataset's PnP corners (own covariances and pixels): the pooled variance
/// of each frame's reprojection residuals (the corners' pixels against their PnP corner
/// projected), over 2 N - 6 degrees of freedom a frame of N corners (its pose took 6); none
/// without PnP corners. Its sigma is lambda / sqrt(2 dof).
std::optional<NoiseEstimate> pnp_pixel_noise(const Input& input) {
  double squares = 0.0;
  int dof = 0;
  for (const Frame& f : input.frames) {
    int corners = 0;
    double frame_squares = 0.0;
    for (const CornerMeasurement& c : f.corners) {
      if (c.covariance_m2.isZero() || !c.pixel.allFinite()) continue;
      frame_squares += (input.rig.camera.project(c.camera_m) - c.pixel).squaredNorm();
      ++corners;
    }
    if (corners <= 3) continue;
    squares += frame_squares;
    dof += 2 * corners - 6;
  }
  if (dof == 0) return std::nullopt;
  NoiseEstimate estimate;
  estimate.components = {std::sqrt(squares / dof), 0.0, 0.0, 0.0};
  estimate.sigma = {estimate.components.lateral_px / std::sqrt(2.0 * dof), 0.0, 0.0, 0.0};
  estimate.fits = 1;
  return estimate;
}

/// The rigid fit with the noise model learned from its residuals (NoiseModel::Kind::learned):
/// fit, estimate the components from the fit's residual rows, fit again with them, until the
/// rows' variances move by under 5 % (twice, as a rule; at most 4 fits). `learned` is the
/// input with the components as estimated.
RigidFit rigid_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options,
                                  const std::array<Line, 2>& starts, bool as_start, Input& learned,
                                  std::optional<NoiseEstimate>& estimate) {
  learned = input;
  RigidFit fit = calibrate_rigid(learned, sweeps, options, starts, std::nullopt, as_start);
  if (input.noise.kind != NoiseModel::Kind::learned || !options.learn_noise) return fit;
  if (fit.component_rows.empty()) {
    // PnP corners: their covariances' scale is the detector's pixel noise, which is what the
    // poses' reprojection residuals show.
    estimate = pnp_pixel_noise(input);
    if (estimate) {
      learned.noise.learned.lateral_px = estimate->components.lateral_px;
      fit.result.learned_noise = estimate;
    }
    return fit;
  }
  // Every component starts above zero, so that the estimate may move each one.
  NoiseComponents start = input.noise.learned;
  start.lateral_px = std::max(start.lateral_px, 0.01);
  start.lateral_m = std::max(start.lateral_m, 1e-5);
  start.depth_m = std::max(start.depth_m, 1e-5);
  start.depth_per_m2 = std::max(start.depth_per_m2, 1e-5);
  detail::Variances current = detail::variances_of(start);
  // No part below a hundredth of where it started: no sensor is that exact, and noise-free
  // input (tests) would otherwise weigh by zero sigmas.
  detail::Variances floor = current;
  for (double& v : floor) v *= 1e-4;
  estimate = learn_components(fit, current, floor, [&](const NoiseComponents& components, RigidFit& last) {
    learned.noise.learned = components;
    last = calibrate_rigid(learned, sweeps, options, starts, std::nullopt, as_start, &last);
    return true;
  });
  learned.noise.learned = estimate->components;
  fit.result.learned_noise = estimate;
  return fit;
}

/// The bundle fit with its own components learned (NoiseModel::Kind::learned) from its pixel
/// and depth rows, as rigid_with_learned_noise learns the 3D corners': from the detector's
/// given noise and the 3D corners' depth components (`input`'s), fit, estimate, fit again from
/// the solution. A pixel fit has no lateral noise in metres: the detector's is in pixels.
Result bundle_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid) {
  NoiseModel noise = input.noise;
  const bool learning = noise.kind == NoiseModel::Kind::learned && options.learn_noise;
  // The pixels start from the detector's noise as given (--pixel-sigma): the 3D corners'
  // lateral part may be at its floor (noise-free 3D corners), and a start far below the
  // pixels' scatter would make the robust loss take every corner for an outlier.
  if (learning) noise.learned.lateral_px = input.noise.pixel_sigma_px;
  BundleFit fit = calibrate_bundle(input, sweeps, options, rigid, noise);
  if (!learning || fit.component_rows.empty()) {
    fit.result.learned_noise = rigid.result.learned_noise;
    return fit.result;
  }
  noise.learned.lateral_m = 0.0;
  detail::Variances current = detail::variances_of(noise.learned);
  // Floors as the 3D fit's, a hundredth of each sigma it learned.
  detail::Variances floor = current;
  for (double& v : floor) v *= 1e-4;
  // Without depths (RGB only) the depth components are none of this fit's.
  if (std::none_of(fit.component_rows.begin(), fit.component_rows.end(), [](const detail::ComponentRow& r) { return r.q[2] > 0.0; })) {
    current[2] = current[3] = floor[2] = floor[3] = 0.0;
  }
  fit.result.learned_noise = learn_components(fit, current, floor, [&](const NoiseComponents& components, BundleFit& last) {
    noise.learned = components;
    BundleFit refit = calibrate_bundle(input, sweeps, options, rigid, noise, &last);
    if (refit.component_rows.empty()) return false;  // it fell back to the rigid fit: keep the last
    last = std::move(refit);
    return true;
  });
  return fit.result;
}

}  // namespace

const char* to_string(NoiseModel::Kind kind) {
  switch (kind) {
    case NoiseModel::Kind::isotropic: return "isotropic";
    case NoiseModel::Kind::rgbd: return "rgbd";
    case NoiseModel::Kind::learned: return "learned";
  }
  return "?";
}

std::string noise_name(const Input& input, const Result& result) {
  // The pixel fit weighs pixels and depths, never the 3D corners' covariances.
  if (result.method == Method::bundle) return to_string(result.noise);
  for (const Frame& f : input.frames) {
    for (const CornerMeasurement& c : f.corners) {
      if (!c.covariance_m2.isZero()) return "own covariances";
    }
  }
  return to_string(result.noise);
}

Result calibrate(const Input& input, const Options& options) {
  const SweepSplit all = detail::split_and_validate(input);
  // The closed-form starts and the measured turn angles come from the rest frame's board
  // (station 0); the fits then take every station.
  const SweepSplit sweeps = of_station(input, all, 0);
  const bool stations = std::any_of(input.frames.begin(), input.frames.end(), [](const Frame& f) { return f.station != 0; });
  if (stations && (options.method == Method::linear || options.method == Method::joint)) {
    throw InputError(std::string("the ") + to_string(options.method) +
                     " method fits one board placement; these frames see several stations: use rigid, refined or bundle");
  }
  const Line pan = detail::linear_axis(input, with_rest(sweeps.rest, sweeps.pan));
  const Line tilt = detail::linear_axis(input, with_rest(sweeps.rest, sweeps.tilt));
  switch (options.method) {
    case Method::linear:
      return with_calibrated_ranges(input, calibrate_per_sweep(input, sweeps, options, pan, tilt));
    case Method::joint:
      return with_calibrated_ranges(
          input, calibrate_per_sweep(
                     input, sweeps, options,
                     detail::joint_axis(input, with_rest(sweeps.rest, sweeps.pan), pan, options.robust_scale_sigma),
                     detail::joint_axis(input, with_rest(sweeps.rest, sweeps.tilt), tilt, options.robust_scale_sigma)));
    case Method::rigid:
    case Method::bundle:
    case Method::refined:
      break;
  }
  Input learned;
  std::optional<NoiseEstimate> estimate;
  // The rigid fit is the pixel fit's start: with intrinsics far off (a poor calibrateCamera
  // estimate to be refined) it may stop short of converging, and the pixel fit goes on.
  const bool as_start = options.method == Method::bundle && options.intrinsics == Intrinsics::refine;
  const RigidFit rigid = rigid_with_learned_noise(input, sweeps, options, {pan, tilt}, as_start, learned, estimate);
  if (options.method == Method::rigid) return rigid.result;
  if (options.method == Method::refined) {
    Result refined = calibrate_rigid(learned, sweeps, options, {pan, tilt}, rigid.servo_priors).result;
    refined.iterations += rigid.result.iterations;
    refined.learned_noise = estimate;
    return refined;
  }
  return bundle_with_learned_noise(learned, sweeps, options, rigid);
}

}  // namespace pantilt::calib
