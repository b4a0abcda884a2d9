/// @file aim.hpp
/// Inverse kinematics (the paper's section 3.3): the pan and tilt angles that put a world
/// target on the camera ray through a chosen pixel (the optical axis by default).
///
/// Unknowns theta = (pan, tilt, s): the point s * d of the unit camera ray d must land on the
/// target t, f(theta) = A_pan(pan) A_tilt(tilt) (s d) - t = 0, three equations in three
/// unknowns, s the range along the ray in metres. Three solvers, kept side by side:
///  - newton (default): Newton's method on these equations, to |f| below 1e-9 m, in two
///    stages. First with tilt and s eliminated in closed form, which leaves one equation in
///    the pan angle (PanEquation: a few scalar operations a step); where that gives no
///    answer (targets nearer the tilt axis than the optical centre is, targets out of reach),
///    damped Newton (Levenberg-Marquardt steps when a plain step does not reduce |f|) on all
///    three unknowns with the analytic 3x3 Jacobian, started from the closed form of the
///    model's own axis directions, which also tells why there is no answer;
///  - jacobian_transpose: the paper's Algorithm 1 exactly, kept as its baseline;
///  - ideal: the closed form of the ideal model (axes through the optical centre along the
///    camera's y and x), the SPCM-style baseline.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <utility>
#include <sstream>
#include <string>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt {

enum class AimSolver { newton, jacobian_transpose, ideal };
enum class AimStatus { ok, unreachable, out_of_limits, no_convergence };

inline const char* to_string(AimSolver solver) {
  switch (solver) {
    case AimSolver::newton: return "newton";
    case AimSolver::jacobian_transpose: return "jacobian-transpose";
    case AimSolver::ideal: return "ideal";
  }
  return "?";
}

inline const char* to_string(AimStatus status) {
  switch (status) {
    case AimStatus::ok: return "ok";
    case AimStatus::unreachable: return "unreachable";
    case AimStatus::out_of_limits: return "out_of_limits";
    case AimStatus::no_convergence: return "no_convergence";
  }
  return "?";
}

struct AimOptions {
  AimSolver solver = AimSolver::newton;
  /// The pixel that should land on the target; the principal point (optical axis) if empty.
  std::optional<Eigen::Vector2d> pixel;
  /// The current pose: of several solutions, the one nearest it is chosen.
  JointAngles from;
  /// newton: stop when |f| is below this (metres).
  double tolerance_m = 1e-9;
  /// newton: Newton steps allowed from each start.
  int max_iterations = 30;
};

struct AimResult {
  AimStatus status = AimStatus::no_convergence;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  /// The pulses for the angles through the servo maps (not quantised: see quantise_pulse_us);
  /// with a map's backlash, the pulse that lands there arriving from below (servo_map.hpp:
  /// take_up_pulse_us says when a move needs a take-up first).
  double pan_us = 0.0;
  double tilt_us = 0.0;
  /// s: the distance from the optical centre to the target along the ray.
  double range_m = 0.0;
  /// |A_pan A_tilt (s d) - t|, the miss of the model's ray point at range s (for `ideal`, s is
  /// the foot of the perpendicular from the target to the model's ray, so this is how far the
  /// ideal answer misses on this rig).
  double residual_m = 0.0;
  /// Newton steps, each with a fresh derivative (newton: of the pan equation, then of the full
  /// search, summed over starts), or the iterations of jacobian_transpose; 0 for ideal.
  int iterations = 0;
  /// Why, when status is not ok.
  std::string message;
};

AimResult aim(const PanTiltModeld& model, const Eigen::Vector3d& target_world_m,
              const AimOptions& options = {});

/// Tracking: a point seen at `pixel` with depth `z_m` (along the optical axis, as a depth
/// camera reports it) while the rig stands at `current` -> the world point -> the aim at it
/// (options.from is replaced by `current`).
struct TrackResult {
  Eigen::Vector3d target_world_m = Eigen::Vector3d::Zero();
  AimResult aim;
};
TrackResult track(const PanTiltModeld& model, const JointAngles& current,
                  const Eigen::Vector2d& pixel, double z_m, AimOptions options = {});

/// The pose to move to before commanding the aim's pulses (pan_us, tilt_us, on the firmware's
/// step) when the servos were last commanded to (from_pan_us, from_tilt_us): empty when
/// neither servo needs a take-up (servo_map.hpp: take_up_pulse_us); else each servo at its
/// take-up pulse, or at its final pulse when it needs none.
inline std::optional<std::pair<double, double>> take_up_pose_us(const PanTiltModeld& model, double pan_us,
                                                                double tilt_us, double from_pan_us,
                                                                double from_tilt_us) {
  const std::optional<double> pan = take_up_pulse_us(model.pan_servo, pan_us, from_pan_us);
  const std::optional<double> tilt = take_up_pulse_us(model.tilt_servo, tilt_us, from_tilt_us);
  if (!pan && !tilt) return std::nullopt;
  return std::pair{pan.value_or(pan_us), tilt.value_or(tilt_us)};
}

/// The axis directions of a model's ideal counterpart: camera y for pan and x for tilt, with
/// the signs of the model's own directions.
inline std::pair<Eigen::Vector3d, Eigen::Vector3d> ideal_directions(const PanTiltModeld& model) {
  return {Eigen::Vector3d::UnitY() * (model.pan_axis.direction().y() < 0.0 ? -1.0 : 1.0),
          Eigen::Vector3d::UnitX() * (model.tilt_axis.direction().x() < 0.0 ? -1.0 : 1.0)};
}

/// The ideal counterpart of a model: axes through the optical centre along ideal_directions,
/// and the model's servos and camera.
inline PanTiltModeld ideal_counterpart(const PanTiltModeld& model) {
  const auto [pan, tilt] = ideal_directions(model);
  return PanTiltModeld::ideal(model.camera, model.pan_servo, model.tilt_servo, pan.y(), tilt.x());
}

namespace aim_detail {

using Eigen::Matrix3d;
using Eigen::Vector3d;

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

/// The residual f = A_pan A_tilt (s d) - t and its Jacobian J = [df/dpan, df/dtilt, df/ds]:
///   u = A_tilt(tilt)(s d),  w = A_pan(pan) u,
///   df/dpan = n_pan x (w - p_pan),  df/dtilt = R_pan (n_tilt x (u - p_tilt)),
///   df/ds = R_pan R_tilt d.
struct Evaluation {
  Vector3d residual;
  Matrix3d jacobian;
};

/// The intermediate points u (after the tilt) and w (after the pan) of the ray point s d.
struct RayPoint {
  Vector3d u;
  Vector3d w;
};

inline RayPoint ray_point(const PanTiltModeld& model, const Vector3d& ray, const Turn& pan_turn,
                          const Turn& tilt_turn, double s) {
  const RotationAxisd& pan = model.pan_axis;
  const RotationAxisd& tilt = model.tilt_axis;
  // Rodrigues on vectors: a few turned vectors cost less than two rotation matrices.
  const Vector3d u = tilt.point() + tilt.turn_vector(s * ray - tilt.point(), tilt_turn.cos, tilt_turn.sin);
  return {u, pan.point() + pan.turn_vector(u - pan.point(), pan_turn.cos, pan_turn.sin)};
}

/// The ray's direction in the world at a pose: R_pan R_tilt d.
inline Vector3d ray_direction(const PanTiltModeld& model, const Vector3d& ray, const Turn& pan_turn,
                              const Turn& tilt_turn) {
  return model.pan_axis.turn_vector(model.tilt_axis.turn_vector(ray, tilt_turn.cos, tilt_turn.sin),
                                    pan_turn.cos, pan_turn.sin);
}

inline Matrix3d jacobian_at(const PanTiltModeld& model, const Vector3d& ray, const Turn& pan_turn,
                            const Turn& tilt_turn, const RayPoint& point) {
  const RotationAxisd& pan = model.pan_axis;
  const RotationAxisd& tilt = model.tilt_axis;
  Matrix3d jacobian;
  jacobian.col(0) = pan.derivative_of_turned_point(point.w);
  jacobian.col(1) = pan.turn_vector(tilt.derivative_of_turned_point(point.u), pan_turn.cos, pan_turn.sin);
  jacobian.col(2) = ray_direction(model, ray, pan_turn, tilt_turn);
  return jacobian;
}

inline Evaluation evaluate(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                           const Turn& pan_turn, const Turn& tilt_turn, double s) {
  const RayPoint point = ray_point(model, ray, pan_turn, tilt_turn, s);
  return {point.w - target, jacobian_at(model, ray, pan_turn, tilt_turn, point)};
}

/// The same at theta = (pan, tilt, s).
inline Evaluation evaluate(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                           const Vector3d& theta) {
  return evaluate(model, ray, target, Turn::of(theta[0]), Turn::of(theta[1]), theta[2]);
}

/// Two turns about intersecting axes (Paden-Kahan subproblem 2): (alpha, beta) with
/// R_a(alpha) R_b(beta) u = v for unit a, b, u, v. The intermediate z = R_b(beta) u must satisfy
/// a.z = a.v, b.z = b.u and |z| = 1; write z = x1 a + x2 b + x3 (a x b). The two branches are
/// the two signs of x3 (`branch` = +1 or -1).
struct TurnPair {
  Turn pan;
  Turn tilt;
  JointAngles angles() const { return {pan.angle(), tilt.angle()}; }
  /// Grows as the pair gets nearer `other` (the sum of the cosines of the differences).
  double closeness(const TurnPair& other) const {
    return pan.closeness(other.pan) + tilt.closeness(other.tilt);
  }
};

/// What the closed form needs of the two axis directions alone, worked out once per aim.
struct AxisPair {
  Vector3d a;
  Vector3d b;
  double c = 0.0;  // a . b
  Vector3d w;      // a x b
  double inverse_w2 = 0.0;
  /// Parallel axes: a one-parameter family of solutions, not a rig.
  bool parallel = true;

  AxisPair(const Vector3d& pan_direction, const Vector3d& tilt_direction)
      : a(pan_direction), b(tilt_direction), c(a.dot(b)), w(a.cross(b)) {
    const double w2 = w.squaredNorm();  // = 1 - c^2
    parallel = w2 < 1e-12;
    if (!parallel) inverse_w2 = 1.0 / w2;
  }
};

/// The turn about a unit axis that takes unit `from` onto `to`, given x = from.to - (n.from)(n.to)
/// and y = n.(from x to) (the cosine and sine times the product of the two vectors' lengths
/// normal to the axis) and `normal_length_squared`, that product: the two normal parts are
/// equally long here, (n.from = n.to), so it is known without a square root.
inline Turn turn_from(double x, double y, double normal_length_squared) {
  if (!(normal_length_squared > 1e-300)) return Turn{};  // from on the axis: any turn will do
  const double inverse = 1.0 / normal_length_squared;
  return {x * inverse, y * inverse};
}

/// One branch of the closed form; false when the direction v cannot be reached.
inline bool solve_two_rotations_branch(const AxisPair& axes, const Vector3d& u, const Vector3d& v,
                                       double branch, TurnPair& solution) {
  if (axes.parallel) return false;
  const double av = axes.a.dot(v);
  const double bu = axes.b.dot(u);
  const double x1 = (av - axes.c * bu) * axes.inverse_w2;
  const double x2 = (bu - axes.c * av) * axes.inverse_w2;
  double x3_squared_w2 = 1.0 - (x1 * x1 + x2 * x2 + 2.0 * axes.c * x1 * x2);
  if (x3_squared_w2 < 0.0) {
    if (x3_squared_w2 < -1e-12) return false;
    x3_squared_w2 = 0.0;
  }
  const Vector3d z = x1 * axes.a + x2 * axes.b + branch * std::sqrt(x3_squared_w2 * axes.inverse_w2) * axes.w;
  // Tilt: about b from u to z (b.z = b.u); pan: about a from z to v (a.z = a.v).
  solution = {turn_from(z.dot(v) - av * av, axes.a.dot(z.cross(v)), 1.0 - av * av),
              turn_from(u.dot(z) - bu * bu, axes.b.dot(u.cross(z)), 1.0 - bu * bu)};
  return true;
}

/// Both branches (they coincide when x3 = 0), with the branch sign of each.
struct TwoRotations {
  std::array<TurnPair, 2> solutions;
  std::array<double, 2> branches{1.0, -1.0};
  int count = 0;
};

inline TwoRotations solve_two_rotations(const AxisPair& axes, const Vector3d& u, const Vector3d& v) {
  TwoRotations result;
  for (const double branch : {1.0, -1.0}) {
    if (solve_two_rotations_branch(axes, u, v, branch, result.solutions[std::size_t(result.count)])) {
      result.branches[std::size_t(result.count)] = branch;
      ++result.count;
    }
  }
  return result;
}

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

inline bool within_limits(const PanTiltModeld& model, double pan_rad, double tilt_rad) {
  return pan_rad >= model.pan_servo.min_rad() && pan_rad <= model.pan_servo.max_rad() &&
         tilt_rad >= model.tilt_servo.min_rad() && tilt_rad <= model.tilt_servo.max_rad();
}

inline double pose_distance(const JointAngles& a, const JointAngles& b) {
  const double pan = a.pan_rad - b.pan_rad;
  const double tilt = a.tilt_rad - b.tilt_rad;
  return std::sqrt(pan * pan + tilt * tilt);
}

inline void fill_pulses(const PanTiltModeld& model, AimResult& result) {
  result.pan_us = model.pan_servo.pulse_from_below_us(result.pan_rad);
  result.tilt_us = model.tilt_servo.pulse_from_below_us(result.tilt_rad);
}

inline std::string limits_message(const PanTiltModeld& model, double pan_rad, double tilt_rad) {
  std::ostringstream message;
  message << "the nearest solution needs pan " << rad_to_deg(pan_rad) << " deg and tilt "
          << rad_to_deg(tilt_rad) << " deg; the servo limits allow pan ["
          << rad_to_deg(model.pan_servo.min_rad()) << ", " << rad_to_deg(model.pan_servo.max_rad())
          << "] deg and tilt [" << rad_to_deg(model.tilt_servo.min_rad()) << ", "
          << rad_to_deg(model.tilt_servo.max_rad()) << "] deg";
  return message.str();
}

/// A point of Newton's search: the two turns and the range s along the ray.
struct AimState {
  Turn pan;
  Turn tilt;
  double s = 0.0;
};

/// The camera's optical centre in the world at a pose: A_pan A_tilt 0.
inline Vector3d optical_centre(const PanTiltModeld& model, const Turn& pan, const Turn& tilt) {
  const RotationAxisd& pan_axis = model.pan_axis;
  const RotationAxisd& tilt_axis = model.tilt_axis;
  const Vector3d u = tilt_axis.point() - tilt_axis.turn_vector(tilt_axis.point(), tilt.cos, tilt.sin);
  return pan_axis.point() + pan_axis.turn_vector(u - pan_axis.point(), pan.cos, pan.sin);
}

/// A start for Newton on one branch: the two-rotation closed form for the model's own axis
/// directions, as if both axes passed through the optical centre (`uncorrected`), corrected
/// once for where the optical centre really is at that pose (the offset the closed form
/// ignores), with s the distance from there to the target.
inline AimState corrected_start(const PanTiltModeld& model, const AxisPair& axes, const Vector3d& ray,
                                const Vector3d& target, const TurnPair& uncorrected, double branch) {
  const Vector3d to_target = target - optical_centre(model, uncorrected.pan, uncorrected.tilt);
  TurnPair start = uncorrected;
  if (to_target.squaredNorm() > 0.0) {
    TurnPair corrected;
    if (solve_two_rotations_branch(axes, ray, to_target.normalized(), branch, corrected)) {
      start = corrected;
    }
  }
  return {start.pan, start.tilt, to_target.norm()};
}

struct NewtonRun {
  AimState state;
  double residual_m = HUGE_VAL;
  int iterations = 0;
  bool converged = false;
  /// Not converged and the gradient J^T f (nearly) vanished: a least-squares minimum that is
  /// not a solution, i.e. no ray through the target near here.
  bool stationary = false;
};

/// Newton's method on f(pan, tilt, s) = 0; a step that does not reduce |f| is retried with
/// Levenberg-Marquardt damping, which falls away again once steps succeed.
inline NewtonRun newton(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                        const AimState& start, double tolerance_m, int max_iterations) {
  NewtonRun run;
  run.state = start;
  Evaluation e = evaluate(model, ray, target, start.pan, start.tilt, start.s);
  // Compared squared: the norm is taken once, at the end.
  const double tolerance_squared = tolerance_m * tolerance_m;
  double residual_squared = e.residual.squaredNorm();
  double damping = 0.0;  // 0: a plain Newton step; > 0: Levenberg-Marquardt
  while (residual_squared >= tolerance_squared && run.iterations < max_iterations) {
    ++run.iterations;
    Vector3d step;
    if (damping == 0.0) {
      step = -(e.jacobian.inverse() * e.residual);
    } else {
      Matrix3d normal = e.jacobian.transpose() * e.jacobian;
      normal.diagonal() *= 1.0 + damping;
      step = -normal.ldlt().solve(e.jacobian.transpose() * e.residual);
    }
    if (!step.allFinite()) {
      damping = damping == 0.0 ? 1e-4 : damping * 10.0;
      continue;
    }
    const AimState trial{run.state.pan.then(step[0]), run.state.tilt.then(step[1]), run.state.s + step[2]};
    const RayPoint trial_point = ray_point(model, ray, trial.pan, trial.tilt, trial.s);
    const Vector3d trial_residual = trial_point.w - target;
    const double trial_squared = trial_residual.squaredNorm();
    if (trial_squared < residual_squared) {
      run.state = trial;
      residual_squared = trial_squared;
      e.residual = trial_residual;
      // The Jacobian only when another step will need it.
      if (trial_squared >= tolerance_squared) e.jacobian = jacobian_at(model, ray, trial.pan, trial.tilt, trial_point);
      damping = damping < 1e-9 ? 0.0 : damping * 0.1;
    } else {
      damping = damping == 0.0 ? 1e-4 : damping * 10.0;
      if (damping > 1e12) break;
    }
  }
  run.residual_m = std::sqrt(residual_squared);
  run.converged = residual_squared < tolerance_squared;
  if (!run.converged) {
    const Vector3d gradient = e.jacobian.transpose() * e.residual;
    // The cosine between the residual and the Jacobian's range: near zero, no direction of
    // (pan, tilt, s) reduces the miss any more.
    run.stationary = gradient.norm() <= 1e-4 * e.jacobian.norm() * run.residual_m;
  }
  return run;
}

/// The aim of a converged run: the angles wrapped into the limits nearest the current pose;
/// status ok, or out_of_limits (without its message) when no wrap is within them.
inline AimResult candidate_from(const PanTiltModeld& model, const NewtonRun& run, const AimOptions& options) {
  AimResult candidate;
  candidate.pan_rad = wrap_into_limits(run.state.pan.angle(), options.from.pan_rad, model.pan_servo.min_rad(),
                                       model.pan_servo.max_rad());
  candidate.tilt_rad = wrap_into_limits(run.state.tilt.angle(), options.from.tilt_rad,
                                        model.tilt_servo.min_rad(), model.tilt_servo.max_rad());
  candidate.range_m = run.state.s;
  candidate.residual_m = run.residual_m;
  fill_pulses(model, candidate);
  candidate.status =
      within_limits(model, candidate.pan_rad, candidate.tilt_rad) ? AimStatus::ok : AimStatus::out_of_limits;
  return candidate;
}

/// The aim reduced to one unknown, the pan angle: Newton in one dimension, the common case's
/// fast path (aim_newton falls back to the three-dimensional search when it gives no answer).
///
/// Turning the target t back by -pan about the pan axis (n_p, p_p) gives
///   q(pan) = q0 + cos(pan) q1 + sin(pan) q2,   r = t - p_p,
///   q0 = p_p + (n_p . r) n_p,  q1 = r - (n_p . r) n_p,  q2 = r x n_p,
/// and the tilt must turn the ray point s d onto q. A turn about the tilt axis (n, p) keeps a
/// point's distance to p and its coordinate n . x along the axis, so it can exactly when
///   |s d - p| = |q - p|:  s = delta + sqrt(delta^2 - |p|^2 + rho)   (delta = d . p, rho = |q - p|^2)
///   n . (s d) = n . q:    F(pan) = h - k s = 0                        (h = n . q, k = n . d).
/// With q1 . q2 = 0 and |q1| = |q2|, h and rho are both x0 + x1 cos(pan) + x2 sin(pan), so F and
/// F' cost a few scalar operations, one square root and one division. The square root's
/// other sign is a point behind the camera whenever rho > |p|^2 (the target farther from p
/// than the optical centre is); nearer targets are left to the full search, which weighs both.
/// Once F = 0, the tilt is the turn about n from s d - p to q - p (Paden-Kahan subproblem 1).
class PanEquation {
 public:
  PanEquation(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target)
      : ray_(ray), tilt_axis_(model.tilt_axis.direction()), tilt_point_(model.tilt_axis.point()) {
    const Vector3d& n_pan = model.pan_axis.direction();
    const Vector3d r = target - model.pan_axis.point();
    const double along = n_pan.dot(r);
    q0_ = model.pan_axis.point() + along * n_pan;
    q1_ = r - along * n_pan;
    q2_ = r.cross(n_pan);
    const Vector3d q0_from_p = q0_ - tilt_point_;
    h_ = {tilt_axis_.dot(q0_), tilt_axis_.dot(q1_), tilt_axis_.dot(q2_)};
    rho_ = {q0_from_p.squaredNorm() + q1_.squaredNorm(), 2.0 * q0_from_p.dot(q1_), 2.0 * q0_from_p.dot(q2_)};
    k_ = tilt_axis_.dot(ray);
    delta_ = ray.dot(tilt_point_);
    p2_ = tilt_point_.squaredNorm();
  }

  struct Roots {
    std::array<Turn, 2> turns;
    int count = 0;
  };

  /// The roots of F with s held at its mean over the pan angle, which misses the true s by
  /// about the axis offsets: starts within a few milliradians. None when F has no root there.
  Roots starts() const {
    Roots roots;
    const double mean_square = delta_ * delta_ - p2_ + rho_[0];
    const double s = delta_ + std::sqrt(std::max(mean_square, 0.0));
    const double amplitude_squared = h_[1] * h_[1] + h_[2] * h_[2];
    if (!(amplitude_squared > 1e-18)) return roots;  // h does not vary with pan
    const double inverse_amplitude = 1.0 / std::sqrt(amplitude_squared);
    // h0 + A cos(pan - phase) = k s: pan = phase +- acos((k s - h0) / A).
    const double c0 = h_[1] * inverse_amplitude;
    const double s0 = h_[2] * inverse_amplitude;
    const double cos_half = (k_ * s - h_[0]) * inverse_amplitude;
    if (!(std::abs(cos_half) <= 1.0)) return roots;
    const double sin_half = std::sqrt(1.0 - cos_half * cos_half);
    roots.turns[0] = {c0 * cos_half - s0 * sin_half, s0 * cos_half + c0 * sin_half};
    roots.turns[1] = {c0 * cos_half + s0 * sin_half, s0 * cos_half - c0 * sin_half};
    roots.count = sin_half > 0.0 ? 2 : 1;
    return roots;
  }

  /// Newton's step on F from `pan`; false where the far root does not apply (rho <= |p|^2).
  bool step(const Turn& pan, double& step_rad) const {
    double rho = 0.0;
    double root = 0.0;
    if (!far_root(pan, rho, root)) return false;
    const double h = value(h_, pan);
    // F = h - k (delta + root), F' = h' - k rho' / (2 root): one division for -F / F'.
    const double f = h - k_ * (delta_ + root);
    const double denominator = 2.0 * root * derivative(h_, pan) - k_ * derivative(rho_, pan);
    step_rad = -2.0 * root * f / denominator;
    return std::isfinite(step_rad);
  }

  /// The whole state at a root's pan angle; false where the far root does not apply. Away from
  /// a root (at a start) the tilt is approximate and its cosine and sine are not quite unit.
  bool state_at(const Turn& pan, AimState& state) const {
    double rho = 0.0;
    double root = 0.0;
    if (!far_root(pan, rho, root)) return false;
    state.pan = pan;
    state.s = delta_ + root;
    const Vector3d from = state.s * ray_ - tilt_point_;
    const Vector3d to = q0_ + pan.cos * q1_ + pan.sin * q2_ - tilt_point_;
    const double from_along = k_ * state.s;  // n . (s d - p), n . p = 0
    // Both normal parts are sqrt(rho - (k s)^2) long at a root of F.
    state.tilt = turn_from(from.dot(to) - from_along * tilt_axis_.dot(to), tilt_axis_.dot(from.cross(to)),
                           rho - from_along * from_along);
    return true;
  }

 private:
  /// rho at `pan` and the far root's square root, sqrt(delta^2 - |p|^2 + rho); false where the
  /// far root does not apply (rho <= |p|^2).
  bool far_root(const Turn& pan, double& rho, double& root) const {
    rho = value(rho_, pan);
    if (!(rho > p2_)) return false;
    root = std::sqrt(delta_ * delta_ - p2_ + rho);
    return true;
  }

  static double value(const std::array<double, 3>& x, const Turn& pan) {
    return x[0] + x[1] * pan.cos + x[2] * pan.sin;
  }
  static double derivative(const std::array<double, 3>& x, const Turn& pan) {
    return x[2] * pan.cos - x[1] * pan.sin;
  }

  Vector3d ray_;
  Vector3d tilt_axis_;
  Vector3d tilt_point_;
  Vector3d q0_, q1_, q2_;
  std::array<double, 3> h_{};
  std::array<double, 3> rho_{};
  double k_ = 0.0;
  double delta_ = 0.0;
  double p2_ = 0.0;
};

/// The fast path: each root of the pan equation, nearest the current pose first, polished by
/// one-dimensional Newton and checked on the full model (|f| below the tolerance, s > 0, within
/// the limits). Empty when that gives no answer; `iterations` counts its Newton steps.
inline std::optional<AimResult> aim_pan_equation(const PanTiltModeld& model, const Vector3d& ray,
                                                 const Vector3d& target, const AimOptions& options,
                                                 const TurnPair& from, int& iterations) {
  // Newton's error after a step is about the square of the step: below 1e-6 rad, it is below
  // 1e-12 rad, a picometre per metre of range.
  constexpr double kLastStep_rad = 1e-6;
  const PanEquation equation(model, ray, target);
  const PanEquation::Roots roots = equation.starts();
  std::array<AimState, 2> states;
  int usable = 0;
  for (int i = 0; i < roots.count; ++i) {
    if (equation.state_at(roots.turns[std::size_t(i)], states[std::size_t(usable)])) ++usable;
  }
  if (usable == 2 && TurnPair{states[1].pan, states[1].tilt}.closeness(from) >
                         TurnPair{states[0].pan, states[0].tilt}.closeness(from)) {
    std::swap(states[0], states[1]);
  }
  for (int i = 0; i < usable; ++i) {
    Turn pan = states[std::size_t(i)].pan;
    bool converged = false;
    for (int n = 0; n < options.max_iterations; ++n) {
      double step_rad = 0.0;
      if (!equation.step(pan, step_rad)) break;
      ++iterations;
      pan = pan.then(step_rad);
      if (std::abs(step_rad) < kLastStep_rad) {
        converged = true;
        break;
      }
    }
    NewtonRun run;
    if (!converged || !equation.state_at(pan, run.state)) continue;
    run.residual_m = (ray_point(model, ray, run.state.pan, run.state.tilt, run.state.s).w - target).norm();
    if (!(run.residual_m < options.tolerance_m) || !(run.state.s > 0.0)) continue;
    AimResult candidate = candidate_from(model, run, options);
    if (candidate.status == AimStatus::ok) {
      candidate.iterations = iterations;
      return candidate;
    }
  }
  return std::nullopt;
}

/// The full search, for what the pan equation leaves: the branches of the closed form, nearest
/// the current pose first; each is corrected and polished by three-dimensional Newton only
/// when the ones before it gave no solution within the limits. It tells why there is no
/// answer: out of the limits, behind the camera, no ray through the target, no convergence.
/// `iterations` are those already spent, to which it adds its own.
inline AimResult aim_newton_search(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                                   const AimOptions& options, const TurnPair& from, int iterations) {
  const AxisPair axes(model.pan_axis.direction(), model.tilt_axis.direction());
  TwoRotations closed_form = solve_two_rotations(axes, ray, target.normalized());
  if (closed_form.count == 2 && closed_form.solutions[1].closeness(from) > closed_form.solutions[0].closeness(from)) {
    std::swap(closed_form.solutions[0], closed_form.solutions[1]);
    std::swap(closed_form.branches[0], closed_form.branches[1]);
  }
  const int starts = std::max(closed_form.count, 1);
  const auto start = [&](int i) {
    if (closed_form.count == 0) {
      // The target's direction is out of reach of the axes' directions alone: try from the
      // current pose; only the offsets could still make it reachable.
      return AimState{from.pan, from.tilt, (target - optical_centre(model, from.pan, from.tilt)).norm()};
    }
    return corrected_start(model, axes, ray, target, closed_form.solutions[std::size_t(i)],
                           closed_form.branches[std::size_t(i)]);
  };

  std::optional<AimResult> outside_limits;
  bool behind_camera = false;
  bool stationary = true;
  NewtonRun best_run;
  for (int i = 0; i < starts; ++i) {
    const NewtonRun run = newton(model, ray, target, start(i), options.tolerance_m, options.max_iterations);
    iterations += run.iterations;
    if (run.residual_m < best_run.residual_m) best_run = run;
    if (!run.converged) {
      stationary = stationary && run.stationary;
      continue;
    }
    if (run.state.s <= 0.0) {
      behind_camera = true;
      continue;
    }
    AimResult candidate = candidate_from(model, run, options);
    if (candidate.status == AimStatus::ok) {
      candidate.iterations = iterations;
      return candidate;
    }
    if (!outside_limits) {
      candidate.message = limits_message(model, candidate.pan_rad, candidate.tilt_rad);
      outside_limits = candidate;
    }
  }
  if (outside_limits) {
    outside_limits->iterations = iterations;
    return *outside_limits;
  }
  AimResult result;
  result.pan_rad = nearest_turn(best_run.state.pan.angle(), options.from.pan_rad);
  result.tilt_rad = nearest_turn(best_run.state.tilt.angle(), options.from.tilt_rad);
  result.range_m = best_run.state.s;
  result.residual_m = best_run.residual_m;
  result.iterations = iterations;
  fill_pulses(model, result);
  std::ostringstream message;
  if (behind_camera) {
    result.status = AimStatus::unreachable;
    message << "the target is behind the camera: the only poses that put the ray's line through "
               "it see it at negative range";
  } else if (stationary) {
    result.status = AimStatus::unreachable;
    message << "no pose puts the ray through the target (the closest miss is "
            << best_run.residual_m * 1e3
            << " mm): it is closer to the axes than their offsets from the camera allow, or its "
               "direction is beyond what the two axes can turn to";
  } else {
    result.status = AimStatus::no_convergence;
    message << "Newton's method did not converge within " << options.max_iterations
            << " iterations from each start (residual " << best_run.residual_m << " m)";
  }
  result.message = message.str();
  return result;
}

inline AimResult aim_newton(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                            const AimOptions& options) {
  const TurnPair from{Turn::of(options.from.pan_rad), Turn::of(options.from.tilt_rad)};
  int iterations = 0;
  if (std::optional<AimResult> fast = aim_pan_equation(model, ray, target, options, from, iterations)) return *fast;
  return aim_newton_search(model, ray, target, options, from, iterations);
}

/// The paper's Algorithm 1 as written: start at pan = tilt = 0 and s = |t| (the paper writes
/// -|P_dst|; its ray runs the other way), step theta += k J^T e with
/// k = <e, J J^T e> / <J J^T e, J J^T e>, stop at |e| < 1 mm or after 100 iterations.
inline AimResult aim_jacobian_transpose(const PanTiltModeld& model, const Vector3d& ray,
                                        const Vector3d& target) {
  constexpr double kStop_m = 1e-3;
  constexpr int kMaxIterations = 100;
  Vector3d theta(0.0, 0.0, target.norm());
  AimResult result;
  Evaluation e = evaluate(model, ray, target, theta);
  double error_m = e.residual.norm();
  while (error_m >= kStop_m && result.iterations < kMaxIterations) {
    ++result.iterations;
    const Vector3d error = -e.residual;  // e = P_dst - P_world
    const Vector3d jt_e = e.jacobian.transpose() * error;
    const Vector3d j_jt_e = e.jacobian * jt_e;
    const double denominator = j_jt_e.squaredNorm();
    if (!(denominator > 0.0)) break;
    theta += (error.dot(j_jt_e) / denominator) * jt_e;
    e = evaluate(model, ray, target, theta);
    error_m = e.residual.norm();
  }
  result.pan_rad = theta[0];
  result.tilt_rad = theta[1];
  result.range_m = theta[2];
  result.residual_m = error_m;
  fill_pulses(model, result);
  if (error_m >= kStop_m) {
    result.status = AimStatus::no_convergence;
    std::ostringstream message;
    message << "the Jacobian-transpose iteration stopped after " << result.iterations
            << " iterations " << error_m * 1e3 << " mm from the target (it stops at 1 mm)";
    result.message = message.str();
  } else if (result.range_m <= 0.0) {
    result.status = AimStatus::unreachable;
    result.message = "the Jacobian-transpose iteration converged to a pose that sees the target behind the camera";
  } else if (!within_limits(model, result.pan_rad, result.tilt_rad)) {
    result.status = AimStatus::out_of_limits;
    result.message = limits_message(model, result.pan_rad, result.tilt_rad);
  } else {
    result.status = AimStatus::ok;
  }
  return result;
}

inline AimResult aim_ideal(const PanTiltModeld& model, const Vector3d& ray, const Vector3d& target,
                           const AimOptions& options) {
  const auto [pan_direction, tilt_direction] = ideal_directions(model);
  const TwoRotations closed_form =
      solve_two_rotations(AxisPair(pan_direction, tilt_direction), ray, target.normalized());
  AimResult result;
  if (closed_form.count == 0 || !target.allFinite() || target.norm() == 0.0) {
    result.status = AimStatus::unreachable;
    result.message = "the ideal model cannot turn the ray to the target's direction";
    return result;
  }
  double best_distance = HUGE_VAL;
  bool found_within_limits = false;
  TurnPair chosen;
  for (int i = 0; i < closed_form.count; ++i) {
    JointAngles pose = closed_form.solutions[std::size_t(i)].angles();
    pose.pan_rad = wrap_into_limits(pose.pan_rad, options.from.pan_rad, model.pan_servo.min_rad(),
                                    model.pan_servo.max_rad());
    pose.tilt_rad = wrap_into_limits(pose.tilt_rad, options.from.tilt_rad, model.tilt_servo.min_rad(),
                                     model.tilt_servo.max_rad());
    const bool inside = within_limits(model, pose.pan_rad, pose.tilt_rad);
    const double distance = pose_distance(pose, options.from);
    if ((inside && !found_within_limits) || (inside == found_within_limits && distance < best_distance)) {
      found_within_limits = inside;
      best_distance = distance;
      result.pan_rad = pose.pan_rad;
      result.tilt_rad = pose.tilt_rad;
      chosen = closed_form.solutions[std::size_t(i)];
    }
  }
  // How the answer lands on the model being aimed: the foot of the perpendicular on its ray.
  const Vector3d centre = optical_centre(model, chosen.pan, chosen.tilt);
  const Vector3d direction = ray_direction(model, ray, chosen.pan, chosen.tilt);
  result.range_m = (target - centre).dot(direction);
  result.residual_m = (ray_point(model, ray, chosen.pan, chosen.tilt, result.range_m).w - target).norm();
  fill_pulses(model, result);
  if (found_within_limits) {
    result.status = AimStatus::ok;
  } else {
    result.status = AimStatus::out_of_limits;
    result.message = limits_message(model, result.pan_rad, result.tilt_rad);
  }
  return result;
}

}  // namespace aim_detail

inline AimResult aim(const PanTiltModeld& model, const Eigen::Vector3d& target_world_m,
                     const AimOptions& options) {
  if (!target_world_m.allFinite()) {
    AimResult result;
    result.status = AimStatus::unreachable;
    result.message = "the target is not a finite point";
    return result;
  }
  const Eigen::Vector3d ray =
      options.pixel ? model.camera.ray(*options.pixel) : Eigen::Vector3d::UnitZ().eval();
  switch (options.solver) {
    case AimSolver::jacobian_transpose:
      return aim_detail::aim_jacobian_transpose(model, ray, target_world_m);
    case AimSolver::ideal:
      return aim_detail::aim_ideal(model, ray, target_world_m, options);
    case AimSolver::newton:
      break;
  }
  return aim_detail::aim_newton(model, ray, target_world_m, options);
}

inline TrackResult track(const PanTiltModeld& model, const JointAngles& current,
                         const Eigen::Vector2d& pixel, double z_m, AimOptions options) {
  TrackResult result;
  result.target_world_m = model.world_from_camera(model.camera.unproject(pixel, z_m),
                                                  current.pan_rad, current.tilt_rad);
  options.from = current;
  result.aim = aim(model, result.target_world_m, options);
  return result;
}

}  // namespace pantilt
