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
///
/// This header is the API; the solvers live in src/core/aim.cpp, their parts in core/detail/
/// (one concept a header, included by the tests and benchmarks that check them).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/pointing_error.hpp"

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
  /// The calibration's uncertainty (io::model_uncertainty, calib::model_uncertainty): when
  /// given, each aim predicts its error (AimResult::predicted_error).
  std::optional<ModelUncertainty> uncertainty;
};

struct AimResult {
  AimStatus status = AimStatus::no_convergence;
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
  /// The pulses for the angles through the servo maps (not quantised: see quantise_pulse_us);
  /// with a map's backlash, the pulse that lands there arriving from below (servo_map.hpp:
  /// servo_approach says how to get there from the last pulse).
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
  /// With status ok: a pulse lies outside the pulses the calibration saw that servo at
  /// (ServoMap::pulse_calibrated), where its map is extrapolated, with the predicted error
  /// when known; empty otherwise.
  std::string warning;
  /// With status ok and AimOptions::uncertainty: the predicted 1-sigma pointing error at the
  /// target (predicted_pointing_error), larger beyond the calibrated range.
  std::optional<PointingError> predicted_error;
};

/// Throws InputError for a target that is not a finite point, or a requested pixel outside
/// the image or where the camera's distortion has no inverse (no ray): those are mistakes in
/// the request, not targets out of reach.
AimResult aim(const PanTiltModel& model, const Eigen::Vector3d& target_world_m,
              const AimOptions& options = {});

/// Tracking: a point seen at `pixel` with depth `z_m` (along the optical axis, as a depth
/// camera reports it) while the rig stands at `current` -> the world point -> the aim at it
/// (options.from is replaced by `current`).
struct TrackResult {
  Eigen::Vector3d target_world_m = Eigen::Vector3d::Zero();
  AimResult aim;
};
TrackResult track(const PanTiltModel& model, const JointAngles& current,
                  const Eigen::Vector2d& pixel, double z_m, AimOptions options = {});

}  // namespace pantilt
