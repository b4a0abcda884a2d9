// Ceres cost functions of the estimators (not installed). Each: the residual's math and units,
// the measurement in const members, a templated operator() (or, where it pays, an analytic
// Evaluate), and Create() with the dimensions.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cmath>

#include "pantilt/core/detail/geometry.hpp"

namespace pantilt::calib::detail {

/// One corner of one frame through the full model (tilt applied first, then pan, both axes in
/// the world frame), whitened by the corner's noise:
///   r = W (v - A_tilt(-tilt) A_pan(-pan) X)            (dimensionless, unit variance)
/// v: the measured corner in this frame's camera frame (m); X: the corner in the world (m);
/// lines as (origin, unit direction) on ceres::LineManifold<3>; angles in rad.
///
/// The Jacobian is analytic: this residual is the whole cost of the rigid fit, and automatic
/// differentiation with 17 Jet components made it most of the solve time. With A(a) x =
/// o + R(a)(x - o), R(a) u = c u + s (n x u) + (1 - c)(n.u) n:
///   dA/dx = R,  dA/do = I - R,  dA/da = n x (A x - o),
///   dA/dn = (-s [u]x + (1 - c)((n.u) I + n u^T)) (I - n n^T)    (u = x - o; the projection:
///           the direction is normalised, so its radial part changes nothing).
/// tests/calib/cost_functions_test.cpp (calib_internal_test) checks it against numeric
/// differentiation (ceres::GradientChecker).
class RigidCornerResidual : public ceres::SizedCostFunction<3, 6, 6, 1, 1, 3> {
 public:
  RigidCornerResidual(const Eigen::Vector3d& measured_m, const Eigen::Matrix3d& whitening)
      : measured_m_(measured_m), whitening_(whitening) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const Turn pan(parameters[0], -parameters[2][0], Eigen::Map<const Eigen::Vector3d>(parameters[4]));
    const Turn tilt(parameters[1], -parameters[3][0], pan.turned);
    Eigen::Vector3d::Map(residuals) = whitening_ * (measured_m_ - tilt.turned);
    if (jacobians == nullptr) return true;
    // d residual / d z = -W for the predicted point z; through the tilt turn to the pan turn.
    const Eigen::Matrix3d minus_w = -whitening_;
    const Eigen::Matrix3d minus_w_rt = minus_w * tilt.rotation;
    using Jacobian6 = Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>>;
    using Jacobian3 = Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>;
    if (jacobians[0] != nullptr) {
      Jacobian6 j(jacobians[0]);
      j.leftCols<3>() = minus_w_rt * pan.d_origin();
      j.rightCols<3>() = minus_w_rt * pan.d_direction();
    }
    if (jacobians[1] != nullptr) {
      Jacobian6 j(jacobians[1]);
      j.leftCols<3>() = minus_w * tilt.d_origin();
      j.rightCols<3>() = minus_w * tilt.d_direction();
    }
    // The angles enter negated (A(-pan), A(-tilt)).
    if (jacobians[2] != nullptr) Eigen::Vector3d::Map(jacobians[2]) = -(minus_w_rt * pan.d_angle());
    if (jacobians[3] != nullptr) Eigen::Vector3d::Map(jacobians[3]) = -(minus_w * tilt.d_angle());
    if (jacobians[4] != nullptr) {
      Jacobian3 j(jacobians[4]);
      j = minus_w_rt * pan.rotation;
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& measured_m, const Eigen::Matrix3d& whitening) {
    return new RigidCornerResidual(measured_m, whitening);
  }

 private:
  /// x turned by angle about the line (origin, direction) = line[0..2], line[3..5] (the
  /// geometry kernel's turn, core/detail/geometry.hpp), and its derivatives, computed only
  /// when asked for (residual-only evaluations skip them).
  struct Turn {
    Turn(const double* line, double angle_rad, const Eigen::Vector3d& x)
        : origin(line), direction(line + 3), c(std::cos(angle_rad)), s(std::sin(angle_rad)), u(x - origin) {
      rotation = pantilt::detail::rotation_matrix(direction, c, s);
      offset = pantilt::detail::turn_vector(direction, u, c, s);
      turned = origin + offset;
    }
    Eigen::Matrix3d d_origin() const { return Eigen::Matrix3d::Identity() - rotation; }
    Eigen::Vector3d d_angle() const { return direction.cross(offset); }
    Eigen::Matrix3d d_direction() const {
      const Eigen::Vector3d n = direction;
      Eigen::Matrix3d u_cross;
      u_cross << 0, -u.z(), u.y(), u.z(), 0, -u.x(), -u.y(), u.x(), 0;
      return (-s * u_cross + (1 - c) * (n.dot(u) * Eigen::Matrix3d::Identity() + n * u.transpose())) *
             (Eigen::Matrix3d::Identity() - n * n.transpose());
    }

    Eigen::Map<const Eigen::Vector3d> origin;
    Eigen::Map<const Eigen::Vector3d> direction;
    double c;
    double s;
    Eigen::Vector3d u;  ///< x - o
    Eigen::Matrix3d rotation;
    Eigen::Vector3d offset;  ///< R (x - o)
    Eigen::Vector3d turned;  ///< o + R (x - o)
  };

  const Eigen::Vector3d measured_m_;
  const Eigen::Matrix3d whitening_;
};

/// A servo move's angle tied to its servo's map by the servo's own scatter (deadband,
/// jitter: what the map cannot say), the refinement's prior:
///   r = (angle - (gain y + bend(y))) / sigma,   y = (pulse - rest) - approach backlash / 2
/// (dimensionless; bend as ServoCurve's, of `terms` coefficients on `scale_us`). approach +1
/// arriving from below, -1 from above; angle and sigma in rad, gain in rad/us, backlash in us.
/// Parameter blocks: angle, gain, backlash, and the curve's coefficients when terms > 0.
class ServoMapResidual : public ceres::CostFunction {
 public:
  ServoMapResidual(double from_rest_us, double approach, double sigma_rad, double scale_us, int terms)
      : from_rest_us_(from_rest_us), approach_(approach), sigma_rad_(sigma_rad), scale_us_(scale_us), terms_(terms) {
    set_num_residuals(1);
    *mutable_parameter_block_sizes() = {1, 1, 1};
    if (terms > 0) mutable_parameter_block_sizes()->push_back(terms);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const double angle = parameters[0][0];
    const double gain = parameters[1][0];
    const double backlash = parameters[2][0];
    const double y = from_rest_us_ - approach_ * backlash / 2;
    const double u = y / scale_us_;
    double bend = 0.0;
    double bend_slope = 0.0;  // d bend / dy
    double lower = u;  // u^(k + 1)
    for (int k = 0; k < terms_; ++k, lower *= u) {
      bend += parameters[3][k] * lower * u;
      bend_slope += (k + 2) * parameters[3][k] * lower / scale_us_;
    }
    residuals[0] = (angle - (gain * y + bend)) / sigma_rad_;
    if (jacobians == nullptr) return true;
    if (jacobians[0] != nullptr) jacobians[0][0] = 1.0 / sigma_rad_;
    if (jacobians[1] != nullptr) jacobians[1][0] = -y / sigma_rad_;
    if (jacobians[2] != nullptr) jacobians[2][0] = (gain + bend_slope) * approach_ / 2 / sigma_rad_;
    if (terms_ > 0 && jacobians[3] != nullptr) {
      double p = u * u;
      for (int k = 0; k < terms_; ++k, p *= u) jacobians[3][k] = -p / sigma_rad_;
    }
    return true;
  }

  static ceres::CostFunction* Create(double from_rest_us, double approach, double sigma_rad, double scale_us = 1.0,
                                     int terms = 0) {
    return new ServoMapResidual(from_rest_us, approach, sigma_rad, scale_us, terms);
  }

 private:
  const double from_rest_us_;
  const double approach_;
  const double sigma_rad_;
  const double scale_us_;
  const int terms_;
};

/// The paper's geometric model of one sweep, its residuals made geometric (metres): corner
/// (i, j) lies on the plane n.v + d + i d_h + j d_w = 0 and on the circle about the axis
/// through c_ij = c - n (i d_h + j d_w) of radius r_ij:
///   r_plane  = n.v + d + i d_h + j d_w                     (out-of-plane distance)
///   r_radius = |(v - c_ij) - n n.(v - c_ij)| - r_ij         (in-plane distance to the circle)
/// n on ceres::SphereManifold<3>; offsets = (d, d_h, d_w); c a point of the axis (its shift
/// along n is a gauge freedom, held by a LineManifold on (c, n) in the caller).
struct CircleResidual {
  CircleResidual(const Eigen::Vector3d& measured_m, int row, int col) : measured_m_(measured_m), row_(row), col_(col) {}

  template <typename T>
  bool operator()(const T* const line, const T* const offsets, const T* const radius, T* residual) const {
    using Vector3 = Eigen::Matrix<T, 3, 1>;
    const Eigen::Map<const Vector3> c(line);
    const Eigen::Map<const Vector3> n(line + 3);
    const Vector3 v = measured_m_.cast<T>();
    const T shift = T(row_) * offsets[1] + T(col_) * offsets[2];
    residual[0] = n.dot(v) + offsets[0] + shift;
    const Vector3 centre = c - n * (shift + offsets[0] + n.dot(c));  // on the axis, in corner (i, j)'s plane
    const Vector3 radial = (v - centre) - n * n.dot(v - centre);
    using std::sqrt;
    residual[1] = sqrt(radial.squaredNorm() + T(1e-30)) - radius[0];
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& measured_m, int row, int col) {
    return new ceres::AutoDiffCostFunction<CircleResidual, 2, 6, 3, 1>(new CircleResidual(measured_m, row, col));
  }

  const Eigen::Vector3d measured_m_;
  const int row_;
  const int col_;
};

}  // namespace pantilt::calib::detail
