/// @file two_rotations.hpp
/// Two turns about intersecting axes (Paden-Kahan subproblem 2): (alpha, beta) with
/// R_a(alpha) R_b(beta) u = v for unit a, b, u, v. The intermediate z = R_b(beta) u must satisfy
/// a.z = a.v, b.z = b.u and |z| = 1; write z = x1 a + x2 b + x3 (a x b). The two branches are
/// the two signs of x3 (`branch` = +1 or -1).
/// The start of the full search and the whole of the ideal solver (aim.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "pantilt/core/detail/turn.hpp"

namespace pantilt::aim_detail {

using Eigen::Vector3d;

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

}  // namespace pantilt::aim_detail
