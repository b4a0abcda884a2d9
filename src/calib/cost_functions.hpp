// Ceres cost functors of the estimators (not installed). Each: the residual's math and units,
// the measurement in const members, a templated operator(), and Create() with the dimensions.
#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>

#include "pantilt/core/rotation_axis.hpp"

namespace pantilt::calib::detail {

/// One corner of one frame through the full model (tilt applied first, then pan, both axes in
/// the world frame), whitened by the corner's noise:
///   r = W (v - A_tilt(-tilt) A_pan(-pan) X)            (dimensionless, unit variance)
/// v: the measured corner in this frame's camera frame (m); X: the corner in the world (m);
/// lines as (origin, unit direction) on ceres::LineManifold<3>; angles in rad.
struct RigidCornerResidual {
  RigidCornerResidual(const Eigen::Vector3d& measured_m, const Eigen::Matrix3d& whitening)
      : measured_m_(measured_m), whitening_(whitening) {}

  template <typename T>
  bool operator()(const T* const pan_line, const T* const tilt_line, const T* const pan_rad,
                  const T* const tilt_rad, const T* const world_m, T* residual) const {
    using Vector3 = Eigen::Matrix<T, 3, 1>;
    const RotationAxis<T> pan(Eigen::Map<const Vector3>(pan_line + 3), Eigen::Map<const Vector3>(pan_line));
    const RotationAxis<T> tilt(Eigen::Map<const Vector3>(tilt_line + 3), Eigen::Map<const Vector3>(tilt_line));
    const Vector3 predicted = tilt.rotate(pan.rotate(Eigen::Map<const Vector3>(world_m), -pan_rad[0]), -tilt_rad[0]);
    Vector3::Map(residual) = whitening_.cast<T>() * (measured_m_.cast<T>() - predicted);
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& measured_m, const Eigen::Matrix3d& whitening) {
    return new ceres::AutoDiffCostFunction<RigidCornerResidual, 3, 6, 6, 1, 1, 3>(
        new RigidCornerResidual(measured_m, whitening));
  }

  const Eigen::Vector3d measured_m_;
  const Eigen::Matrix3d whitening_;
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
