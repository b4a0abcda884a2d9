/// @file rotation_axis.hpp
/// A rotation axis as a line in space: a unit direction and the point on the line closest
/// to the origin. Rotates points about the line (Rodrigues), gives the rigid transform of a
/// turn by an angle, and the derivative of a turned point with respect to the angle.
///
/// Invariant: |direction| = 1 and point . direction = 0 (the canonical point).
/// Plain doubles; the turn itself is the geometry kernel's (core/detail/geometry.hpp), which the
/// calibration's cost functions share with ceres::Jet.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "pantilt/core/detail/geometry.hpp"
#include "pantilt/core/error.hpp"

namespace pantilt {

class RotationAxis {
 public:
  using Vector3 = Eigen::Vector3d;
  using Matrix3 = Eigen::Matrix3d;
  using Isometry3 = Eigen::Isometry3d;

  /// The camera's x axis through the origin.
  RotationAxis() : direction_(Vector3::UnitX()), point_(Vector3::Zero()) {}

  /// Any direction (normalised here) and any point on the line (moved to the canonical one).
  /// Throws InputError for a zero or non-finite direction.
  RotationAxis(const Vector3& direction, const Vector3& any_point_on_line) {
    const double norm = direction.norm();
    if (!(norm > 0.0) || !direction.allFinite() || !any_point_on_line.allFinite()) {
      throw InputError("RotationAxis: the direction must be finite and non-zero, and the point finite");
    }
    // Values already canonical to rounding (a unit direction, the point nearest the origin, as
    // a calibration file holds them) are kept as they are, so that writing an axis and reading
    // it back gives the same doubles. One projection leaves |n.p| at a few epsilon |p|; 64
    // epsilon (1.4e-14 |p|: 1e-15 m along the axis for a point 10 cm out) covers it.
    constexpr double kRounding = 64.0 * std::numeric_limits<double>::epsilon();
    direction_ = std::abs(norm - 1.0) <= kRounding ? direction : Vector3(direction / norm);
    const double along = direction_.dot(any_point_on_line);
    point_ = std::abs(along) <= kRounding * any_point_on_line.norm() ? any_point_on_line
                                                                      : Vector3(any_point_on_line - direction_ * along);
  }

  const Vector3& direction() const { return direction_; }
  /// The point on the axis closest to the origin.
  const Vector3& point() const { return point_; }

  /// The rotation matrix of a turn by angle_rad about the direction (right-hand rule).
  Matrix3 rotation(double angle_rad) const {
    return rotation_from_cos_sin(std::cos(angle_rad), std::sin(angle_rad));
  }

  /// Rodrigues' formula, R = c I + s [n]x + (1 - c) n n^T, for a turn whose cosine and sine
  /// are given (c^2 + s^2 = 1): lets a solver that tracks them skip the trigonometry.
  Matrix3 rotation_from_cos_sin(double c, double s) const { return detail::rotation_matrix(direction_, c, s); }

  /// The rigid transform T R(angle) T^-1 of the paper's Eq. 9: turns points about the line.
  Isometry3 isometry(double angle_rad) const {
    Isometry3 transform = Isometry3::Identity();
    const Matrix3 r = rotation(angle_rad);
    transform.linear() = r;
    transform.translation() = point_ - r * point_;
    return transform;
  }

  /// v turned about the direction (a free vector: the line's position does not matter) by the
  /// turn whose cosine and sine are given: c v + s (n x v) + (1 - c)(n . v) n.
  Vector3 turn_vector(const Vector3& v, double c, double s) const { return detail::turn_vector(direction_, v, c, s); }

  /// x turned by angle_rad about the line (Rodrigues on the vector: cheaper than the matrix).
  Vector3 rotate(const Vector3& x, double angle_rad) const {
    return detail::turn_about_line(point_, direction_, angle_rad, x);
  }

  /// d/d(angle) of rotate(x, angle), given the already turned point y = rotate(x, angle):
  /// the velocity of a point on a circle about the line, n x (y - p).
  Vector3 derivative_of_turned_point(const Vector3& turned_point) const {
    return direction_.cross(turned_point - point_);
  }

  /// The same axis with the opposite direction (a turn by a is a turn by -a about it).
  RotationAxis reversed() const { return RotationAxis(-direction_, point_); }

 private:
  Vector3 direction_;
  Vector3 point_;
};

/// The angle between two axes' directions (rad, 0 to pi): how far an estimated direction is from
/// the truth's.
inline double direction_difference_rad(const RotationAxis& a, const RotationAxis& b) {
  return std::acos(std::clamp(a.direction().dot(b.direction()), -1.0, 1.0));
}

/// The angle between an axis' line and a unit direction, either way along it (rad, 0 to pi/2):
/// how far an axis lies from the camera axis it nominally turns about.
inline double line_angle_rad(const RotationAxis& axis, const Eigen::Vector3d& direction) {
  return std::acos(std::min(1.0, std::abs(axis.direction().dot(direction))));
}

/// The distance between two axes' canonical points (m).
inline double point_distance_m(const RotationAxis& a, const RotationAxis& b) { return (a.point() - b.point()).norm(); }

}  // namespace pantilt
