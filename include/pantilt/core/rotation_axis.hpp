/// @file rotation_axis.hpp
/// A rotation axis as a line in space: a unit direction and the point on the line closest
/// to the origin. Rotates points about the line (Rodrigues), gives the rigid transform of a
/// turn by an angle, and the derivative of a turned point with respect to the angle.
///
/// Invariant: |direction| = 1 and point . direction = 0 (the canonical point).
/// Templated on the scalar so that ceres::Jet passes through.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <type_traits>

#include "pantilt/core/error.hpp"

namespace pantilt {

template <typename Scalar>
class RotationAxis {
 public:
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;
  using Matrix3 = Eigen::Matrix<Scalar, 3, 3>;
  using Isometry3 = Eigen::Transform<Scalar, 3, Eigen::Isometry>;

  /// The camera's x axis through the origin.
  RotationAxis() : direction_(Vector3::UnitX()), point_(Vector3::Zero()) {}

  /// Any direction (normalised here) and any point on the line (moved to the canonical one).
  /// Throws InputError for a zero or non-finite direction.
  RotationAxis(const Vector3& direction, const Vector3& any_point_on_line) {
    const Scalar norm = direction.norm();
    // Checked for plain numbers only: Jets are made from axes that passed this check.
    if constexpr (std::is_floating_point_v<Scalar>) {
      if (!(norm > Scalar(0)) || !direction.allFinite() || !any_point_on_line.allFinite()) {
        throw InputError(
            "RotationAxis: the direction must be finite and non-zero, and the point finite");
      }
    }
    direction_ = direction / norm;
    point_ = any_point_on_line - direction_ * direction_.dot(any_point_on_line);
  }

  const Vector3& direction() const { return direction_; }
  /// The point on the axis closest to the origin.
  const Vector3& point() const { return point_; }

  /// The rotation matrix of a turn by angle_rad about the direction (right-hand rule).
  Matrix3 rotation(const Scalar& angle_rad) const {
    using std::cos;
    using std::sin;
    return rotation_from_cos_sin(cos(angle_rad), sin(angle_rad));
  }

  /// Rodrigues' formula, R = c I + s [n]x + (1 - c) n n^T, for a turn whose cosine and sine
  /// are given (c^2 + s^2 = 1): lets a solver that tracks them skip the trigonometry.
  Matrix3 rotation_from_cos_sin(const Scalar& c, const Scalar& s) const {
    const Vector3& n = direction_;
    Matrix3 n_cross;
    n_cross << Scalar(0), -n.z(), n.y(), n.z(), Scalar(0), -n.x(), -n.y(), n.x(), Scalar(0);
    return Matrix3::Identity() * c + n_cross * s + (n * n.transpose()) * (Scalar(1) - c);
  }

  /// The rigid transform T R(angle) T^-1 of the paper's Eq. 9: turns points about the line.
  Isometry3 isometry(const Scalar& angle_rad) const {
    Isometry3 transform = Isometry3::Identity();
    const Matrix3 r = rotation(angle_rad);
    transform.linear() = r;
    transform.translation() = point_ - r * point_;
    return transform;
  }

  /// v turned about the direction (a free vector: the line's position does not matter) by the
  /// turn whose cosine and sine are given: c v + s (n x v) + (1 - c)(n . v) n.
  Vector3 turn_vector(const Vector3& v, const Scalar& c, const Scalar& s) const {
    const Vector3& n = direction_;
    return c * v + s * n.cross(v) + ((Scalar(1) - c) * n.dot(v)) * n;
  }

  /// x turned by angle_rad about the line (Rodrigues on the vector: cheaper than the matrix,
  /// which matters when Scalar is a ceres::Jet).
  Vector3 rotate(const Vector3& x, const Scalar& angle_rad) const {
    using std::cos;
    using std::sin;
    return point_ + turn_vector(x - point_, cos(angle_rad), sin(angle_rad));
  }

  /// d/d(angle) of rotate(x, angle), given the already turned point y = rotate(x, angle):
  /// the velocity of a point on a circle about the line, n x (y - p).
  Vector3 derivative_of_turned_point(const Vector3& turned_point) const {
    return direction_.cross(turned_point - point_);
  }

  /// The same axis with the opposite direction (a turn by a is a turn by -a about it).
  RotationAxis reversed() const { return RotationAxis(-direction_, point_); }

  template <typename Other>
  RotationAxis<Other> cast() const {
    return RotationAxis<Other>(direction_.template cast<Other>(), point_.template cast<Other>());
  }

 private:
  Vector3 direction_;
  Vector3 point_;
};

using RotationAxisd = RotationAxis<double>;

}  // namespace pantilt
