// The aim solvers (aim.hpp, core/detail/aim_solvers.hpp): newton's two stages, the paper's
// Jacobian-transpose iteration and the ideal closed form, and what they share: the limits,
// the pulses and the messages that say why there is no answer.
#include "pantilt/core/aim.hpp"

#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <tuple>
#include <utility>

#include "pantilt/core/detail/aim_residual.hpp"
#include "pantilt/core/detail/aim_solvers.hpp"
#include "pantilt/core/detail/pan_equation.hpp"
#include "pantilt/core/detail/two_rotations.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt {
namespace aim_detail {
namespace {

using Eigen::Matrix3d;

bool within_limits(const PanTiltModel& model, double pan_rad, double tilt_rad) {
  return pan_rad >= model.pan_servo.min_rad() && pan_rad <= model.pan_servo.max_rad() &&
         tilt_rad >= model.tilt_servo.min_rad() && tilt_rad <= model.tilt_servo.max_rad();
}

void fill_pulses(const PanTiltModel& model, AimResult& result) {
  result.pan_us = model.pan_servo.pulse_from_below_us(result.pan_rad);
  result.tilt_us = model.tilt_servo.pulse_from_below_us(result.tilt_rad);
}

std::string limits_message(const PanTiltModel& model, double pan_rad, double tilt_rad) {
  std::ostringstream message;
  message << "the nearest solution needs pan " << rad_to_deg(pan_rad) << " deg and tilt "
          << rad_to_deg(tilt_rad) << " deg; the servo limits allow pan ["
          << rad_to_deg(model.pan_servo.min_rad()) << ", " << rad_to_deg(model.pan_servo.max_rad())
          << "] deg and tilt [" << rad_to_deg(model.tilt_servo.min_rad()) << ", "
          << rad_to_deg(model.tilt_servo.max_rad()) << "] deg";
  return message.str();
}

/// A start for Newton on one branch: the two-rotation closed form for the model's own axis
/// directions, as if both axes passed through the optical centre (`uncorrected`), corrected
/// once for where the optical centre really is at that pose (the offset the closed form
/// ignores), with s the distance from there to the target.
AimState corrected_start(const PanTiltModel& model, const AxisPair& axes, const Vector3d& ray,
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
NewtonRun newton(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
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
AimResult candidate_from(const PanTiltModel& model, const NewtonRun& run, const AimOptions& options) {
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

}  // namespace

/// The fast path: each root of the pan equation, nearest the current pose first, polished by
/// one-dimensional Newton and checked on the full model (|f| below the tolerance, s > 0, within
/// the limits). Empty when that gives no answer; `iterations` counts its Newton steps.
std::optional<AimResult> aim_pan_equation(const PanTiltModel& model, const Vector3d& ray,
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
/// How near the ray (from the camera centre, along `ray` in the camera) comes to the pan axis
/// over the tilt limits (sampled, 1/2 deg apart or finer), m. Turning about pan keeps every
/// distance from the pan axis, so a target nearer the axis than this is out of reach.
double closest_ray_to_pan_axis_m(const PanTiltModel& model, const Vector3d& ray) {
  const Vector3d n = model.pan_axis.direction();
  const Vector3d p = model.pan_axis.point();
  const double low = model.tilt_servo.min_rad();
  const double high = model.tilt_servo.max_rad();
  const int steps = std::max(2, int(std::ceil((high - low) / deg_to_rad(0.5))));
  double closest = HUGE_VAL;
  for (int i = 0; i <= steps; ++i) {
    const Eigen::Isometry3d pose = model.world_T_camera(0.0, low + (high - low) * i / steps);
    const Vector3d origin = pose.translation() - p;
    const Vector3d direction = pose.linear() * ray.normalized();
    // The ray's point nearest the axis line: minimise |(o + s d) x n| over s >= 0.
    const Vector3d o_across = origin - origin.dot(n) * n;
    const Vector3d d_across = direction - direction.dot(n) * n;
    const double s = d_across.squaredNorm() > 0.0 ? std::max(0.0, -o_across.dot(d_across) / d_across.squaredNorm()) : 0.0;
    closest = std::min(closest, (o_across + s * d_across).norm());
  }
  return closest;
}

AimResult aim_newton_search(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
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
  } else if (const double nearest_m = closest_ray_to_pan_axis_m(model, ray),
             target_m = (target - model.pan_axis.point()).cross(model.pan_axis.direction()).norm();
             target_m < nearest_m) {
    // On or near the pan axis: no pan turns the ray to it (Newton wanders, pan undefined).
    result.status = AimStatus::unreachable;
    message << "the target is " << target_m * 1e3 << " mm from the pan axis, and the ray never comes nearer than "
            << nearest_m * 1e3 << " mm to it at any tilt: it is closer to the axes than their offsets from the "
               "camera allow";
  } else {
    result.status = AimStatus::no_convergence;
    message << "Newton's method did not converge within " << options.max_iterations
            << " iterations from each start (residual " << best_run.residual_m << " m)";
  }
  result.message = message.str();
  return result;
}

AimResult aim_newton(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                     const AimOptions& options) {
  const TurnPair from{Turn::of(options.from.pan_rad), Turn::of(options.from.tilt_rad)};
  int iterations = 0;
  if (std::optional<AimResult> fast = aim_pan_equation(model, ray, target, options, from, iterations)) return *fast;
  return aim_newton_search(model, ray, target, options, from, iterations);
}

/// The paper's Algorithm 1 as written: start at pan = tilt = 0 and s = |t| (the paper writes
/// -|P_dst|; its ray runs the other way), step theta += k J^T e with
/// k = <e, J J^T e> / <J J^T e, J J^T e>, stop at |e| < 1 mm or after 100 iterations.
AimResult aim_jacobian_transpose(const PanTiltModel& model, const Vector3d& ray,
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

AimResult aim_ideal(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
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

namespace {

/// "pan 2210.5 us lies outside ..." for each servo whose pulse the calibration did not see.
std::string extrapolation_warning(const PanTiltModel& model, const AimResult& result) {
  std::string warning;
  for (const auto& [name, map, pulse_us] :
       {std::tuple{"pan", &model.pan_servo, result.pan_us}, std::tuple{"tilt", &model.tilt_servo, result.tilt_us}}) {
    if (map->pulse_calibrated(pulse_us)) continue;
    char text[240];
    std::snprintf(text, sizeof text,
                  "%s%s pulse %.1f us lies outside the pulses the calibration saw (%.1f..%.1f us): its map is "
                  "extrapolated there; a board station there would calibrate it",
                  warning.empty() ? "" : "; ", name, pulse_us, map->calibrated_low_us(), map->calibrated_high_us());
    warning += text;
  }
  if (!warning.empty() && result.predicted_error) {
    char text[120];
    std::snprintf(text, sizeof text, " (predicted error %.3g mm, %.3g px at 1 sigma)", result.predicted_error->sigma_mm,
                  result.predicted_error->sigma_px);
    warning += text;
  }
  return warning;
}

}  // namespace

AimResult aim(const PanTiltModel& model, const Eigen::Vector3d& target_world_m,
              const AimOptions& options) {
  const auto text = [](const auto& vector) {
    std::ostringstream out;
    out << "(";
    for (Eigen::Index i = 0; i < vector.size(); ++i) out << (i > 0 ? ", " : "") << vector[i];
    out << ")";
    return out.str();
  };
  if (!target_world_m.allFinite()) throw InputError("the target " + text(target_world_m) + " is not a finite point");
  Eigen::Vector3d ray = Eigen::Vector3d::UnitZ();
  if (options.pixel) {
    const Eigen::Vector2d& pixel = *options.pixel;
    const PinholeCamera& camera = model.camera;
    if (!(pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() <= camera.width - 0.5 && pixel.y() <= camera.height - 0.5)) {
      throw InputError("the pixel " + text(pixel) + " lies outside the " + std::to_string(camera.width) + " x " +
                       std::to_string(camera.height) + " image");
    }
    const std::optional<Eigen::Vector3d> pixel_ray = camera.try_ray(pixel);
    if (!pixel_ray) {
      throw InputError("the pixel " + text(pixel) + " has no ray: the camera's distortion cannot be inverted there "
                       "(its coefficients fold the lens' map inside the image)");
    }
    ray = *pixel_ray;
  }
  AimResult result;
  switch (options.solver) {
    case AimSolver::jacobian_transpose:
      result = aim_detail::aim_jacobian_transpose(model, ray, target_world_m);
      break;
    case AimSolver::ideal:
      result = aim_detail::aim_ideal(model, ray, target_world_m, options);
      break;
    case AimSolver::newton:
      result = aim_detail::aim_newton(model, ray, target_world_m, options);
      break;
  }
  if (result.status == AimStatus::ok) {
    if (options.uncertainty) {
      result.predicted_error = predicted_pointing_error(model, *options.uncertainty, result.pan_rad, result.tilt_rad,
                                                        result.pan_us, result.tilt_us, result.range_m,
                                                        options.pixel.value_or(model.camera.principal_point()));
    }
    result.warning = extrapolation_warning(model, result);
  }
  return result;
}

TrackResult track(const PanTiltModel& model, const JointAngles& current,
                  const Eigen::Vector2d& pixel, double z_m, AimOptions options) {
  TrackResult result;
  result.target_world_m = model.world_from_camera(model.camera.unproject(pixel, z_m),
                                                  current.pan_rad, current.tilt_rad);
  options.from = current;
  result.aim = aim(model, result.target_world_m, options);
  return result;
}

}  // namespace pantilt
