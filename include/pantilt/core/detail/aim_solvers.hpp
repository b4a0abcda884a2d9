/// @file aim_solvers.hpp
/// The aim solvers of aim.hpp one by one, for the tests and benchmarks that check each stage
/// (src/core/aim.cpp defines them; aim() chooses among them).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "pantilt/core/aim.hpp"
#include "pantilt/core/detail/turn.hpp"

namespace pantilt::aim_detail {

using Eigen::Vector3d;

/// The fast path: each root of the pan equation, nearest the current pose first, polished by
/// one-dimensional Newton and checked on the full model (|f| below the tolerance, s > 0, within
/// the limits). Empty when that gives no answer; `iterations` counts its Newton steps.
std::optional<AimResult> aim_pan_equation(const PanTiltModel& model, const Vector3d& ray,
                                          const Vector3d& target, const AimOptions& options,
                                          const TurnPair& from, int& iterations);

/// The full search, for what the pan equation leaves: the branches of the closed form, nearest
/// the current pose first; each is corrected and polished by three-dimensional Newton only
/// when the ones before it gave no solution within the limits. It tells why there is no
/// answer: out of the limits, behind the camera, no ray through the target, no convergence.
/// `iterations` are those already spent, to which it adds its own.
AimResult aim_newton_search(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                            const AimOptions& options, const TurnPair& from, int iterations);

/// newton: the pan equation, then the full search for what it leaves.
AimResult aim_newton(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                     const AimOptions& options);

/// The paper's Algorithm 1 as written: start at pan = tilt = 0 and s = |t| (the paper writes
/// -|P_dst|; its ray runs the other way), step theta += k J^T e with
/// k = <e, J J^T e> / <J J^T e, J J^T e>, stop at |e| < 1 mm or after 100 iterations.
AimResult aim_jacobian_transpose(const PanTiltModel& model, const Vector3d& ray,
                                 const Vector3d& target);

/// ideal: the closed form of the model's ideal counterpart, landed on the model's own ray.
AimResult aim_ideal(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target,
                    const AimOptions& options);

}  // namespace pantilt::aim_detail
