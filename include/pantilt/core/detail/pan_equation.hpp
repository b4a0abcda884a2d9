/// @file pan_equation.hpp
/// The aim reduced to one equation in the pan angle, newton's first stage (aim.hpp).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>

#include "pantilt/core/detail/aim_residual.hpp"
#include "pantilt/core/detail/two_rotations.hpp"

namespace pantilt::aim_detail {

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
  PanEquation(const PanTiltModel& model, const Vector3d& ray, const Vector3d& target)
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

}  // namespace pantilt::aim_detail
