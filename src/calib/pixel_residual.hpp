// The bundle method's residuals (not installed): one board corner's pixel through the whole
// model and the camera, and on RGB-D its depth. Their Create() live in pixel_residual.cpp, the
// one translation unit that instantiates the automatic differentiation, so it compiles once.
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

#include "pantilt/core/detail/geometry.hpp"

namespace pantilt::calib::detail {

/// Board corner X_b in a frame's camera: X = R(w) s X_b + t at rest (s: the board's scale
/// against its given squares, held at 1 but for testing it), then x = A_tilt(-tilt) A_pan(-pan)
/// X (see PixelResidual), through the geometry kernel (core/detail/geometry.hpp).
template <typename T>
Eigen::Matrix<T, 3, 1> corner_in_camera(const Eigen::Vector3d& corner_board_m, const T* pan_line, const T* tilt_line,
                                        const T* pan, const T* tilt, const T* board_pose, const T* board_scale) {
  using Vector3 = Eigen::Matrix<T, 3, 1>;
  const T corner[3] = {T(corner_board_m.x()) * board_scale[0], T(corner_board_m.y()) * board_scale[0],
                       T(corner_board_m.z()) * board_scale[0]};
  T world[3];
  ceres::AngleAxisRotatePoint(board_pose, corner, world);
  const Vector3 x(world[0] + board_pose[3], world[1] + board_pose[4], world[2] + board_pose[5]);
  return pantilt::detail::camera_from_world(Eigen::Map<const Vector3>(pan_line), Eigen::Map<const Vector3>(pan_line + 3),
                                            Eigen::Map<const Vector3>(tilt_line), Eigen::Map<const Vector3>(tilt_line + 3),
                                            pan[0], tilt[0], x);
}

/// Board corner X_b (board frame, from its geometry) to its pixel at a frame's angles:
///   X = R(w) s X_b + t                                 (the board at rest, in the world; s its
///                                                      scale, held at 1 but for its test)
///   x = A_tilt(-tilt) A_pan(-pan) X                    (in this frame's camera)
///   r = W (project(K, k1 k2 p1 p2 k3; x) - u)         (W: whitens the pixel's covariance,
///                                                      W^T W = C^-1; sigma^-1 I for one sigma)
/// Lines as (origin, unit direction) on ceres::LineManifold<3>, A(a) y = o + R(n, a)(y - o);
/// board pose (w, t): angle-axis and translation (m); intrinsics (fx, fy, cx, cy, k1, k2, p1,
/// p2, k3), OpenCV's model as the geometry kernel writes it; angles in rad.
///
/// Automatic differentiation: 6 + 6 + 1 + 1 + 6 + 9 + 1 parameters. The rigid fit's analytic
/// Jacobian paid because that fit ran on every calibration; this one is to be made analytic
/// when the bundle method becomes the default for image datasets (issue 14).
struct PixelResidual {
  PixelResidual(const Eigen::Vector2d& pixel, const Eigen::Vector3d& corner_board_m, const Eigen::Matrix2d& whitening)
      : pixel_(pixel), corner_board_m_(corner_board_m), whitening_(whitening) {}

  template <typename T>
  bool operator()(const T* const pan_line, const T* const tilt_line, const T* const pan, const T* const tilt,
                  const T* const board_pose, const T* const intrinsics, const T* const board_scale, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x =
        corner_in_camera(corner_board_m_, pan_line, tilt_line, pan, tilt, board_pose, board_scale);
    const Eigen::Matrix<T, 2, 1> projected =
        pantilt::detail::project(intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3], intrinsics + 4, x);
    const T du = projected.x() - T(pixel_.x());
    const T dv = projected.y() - T(pixel_.y());
    residual[0] = T(whitening_(0, 0)) * du + T(whitening_(0, 1)) * dv;
    residual[1] = T(whitening_(1, 0)) * du + T(whitening_(1, 1)) * dv;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector2d& pixel, const Eigen::Vector3d& corner_board_m,
                                     const Eigen::Matrix2d& whitening);

 private:
  const Eigen::Vector2d pixel_;
  const Eigen::Vector3d corner_board_m_;
  const Eigen::Matrix2d whitening_;
};

/// On an RGB-D frame, the depth the sensor measured at the corner against the model's:
///   r = (z(x) - depth) / sigma_z(depth),  x as in PixelResidual (the camera plays no part).
struct DepthResidual {
  DepthResidual(double depth_m, const Eigen::Vector3d& corner_board_m, double sigma_m)
      : depth_m_(depth_m), corner_board_m_(corner_board_m), sigma_m_(sigma_m) {}

  template <typename T>
  bool operator()(const T* const pan_line, const T* const tilt_line, const T* const pan, const T* const tilt,
                  const T* const board_pose, const T* const board_scale, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x =
        corner_in_camera(corner_board_m_, pan_line, tilt_line, pan, tilt, board_pose, board_scale);
    residual[0] = (x.z() - T(depth_m_)) / T(sigma_m_);
    return true;
  }

  static ceres::CostFunction* Create(double depth_m, const Eigen::Vector3d& corner_board_m, double sigma_m);

 private:
  const double depth_m_;
  const Eigen::Vector3d corner_board_m_;
  const double sigma_m_;
};

}  // namespace pantilt::calib::detail
