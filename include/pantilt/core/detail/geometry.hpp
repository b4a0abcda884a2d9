/// @file geometry.hpp
/// The rig's geometry, written once and templated on the scalar, so that the core types use it
/// with double and the calibration's cost functions with ceres::Jet (automatic
/// differentiation) or with double beside their analytic Jacobians. The conventions are stated
/// here, where they are owned:
///  - A rotation axis is a line: a point o on it and a unit direction n. A turn by angle a
///    about it maps x to o + R(n, a)(x - o), right-handed about n, with Rodrigues' formula
///    R(n, a) u = c u + s (n x u) + (1 - c)(n . u) n, c = cos a, s = sin a.
///  - The rig turns tilt first, then pan (the tilt servo rides on the pan arm), both axes in the
///    world, the camera at rest: p_world = A_pan(pan) A_tilt(tilt) p_camera, so a point fixed in
///    the world is seen at p_camera = A_tilt(-tilt) A_pan(-pan) p_world.
///  - The camera is OpenCV's pinhole with its 5-coefficient distortion (k1, k2, p1, p2, k3):
///    x' = X/Z, y' = Y/Z, r^2 = x'^2 + y'^2,
///    x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x'y' + p2 (r^2 + 2 x'^2),
///    y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x'y',
///    u = fx x'' + cx, v = fy y'' + cy; x right, y down, z forward; pixel centres at integers.
/// tests/core/geometry_test.cpp runs each function with double and with ceres::Jet.
#pragma once

#include <Eigen/Core>

namespace pantilt::detail {

template <typename T>
using Vector2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

/// R(n) u for the turn whose cosine and sine are c and s (c^2 + s^2 = 1), on the vector:
/// c u + s (n x u) + (1 - c)(n . u) n.
template <typename T, typename N, typename U>
Vector3<T> turn_vector(const Eigen::MatrixBase<N>& n, const Eigen::MatrixBase<U>& u, const T& c, const T& s) {
  return c * u + s * n.cross(u) + ((T(1) - c) * n.dot(u)) * n;
}

/// The rotation matrix of that turn, c I + s [n]x + (1 - c) n n^T.
template <typename T, typename N>
Matrix3<T> rotation_matrix(const Eigen::MatrixBase<N>& n, const T& c, const T& s) {
  Matrix3<T> n_cross;
  n_cross << T(0), -n.z(), n.y(), n.z(), T(0), -n.x(), -n.y(), n.x(), T(0);
  return Matrix3<T>::Identity() * c + n_cross * s + (n * n.transpose()) * (T(1) - c);
}

/// x turned by the angle whose cosine and sine are c and s about the line (o, n).
template <typename T, typename O, typename N, typename X>
Vector3<T> turn_about_line(const Eigen::MatrixBase<O>& o, const Eigen::MatrixBase<N>& n, const T& c, const T& s,
                           const Eigen::MatrixBase<X>& x) {
  return o + turn_vector<T>(n, x - o, c, s);
}

/// x turned by `angle_rad` about the line (o, n).
template <typename T, typename O, typename N, typename X>
Vector3<T> turn_about_line(const Eigen::MatrixBase<O>& o, const Eigen::MatrixBase<N>& n, const T& angle_rad,
                           const Eigen::MatrixBase<X>& x) {
  using std::cos;
  using std::sin;
  return turn_about_line<T>(o, n, T(cos(angle_rad)), T(sin(angle_rad)), x);
}

/// A world point seen in the camera at (pan, tilt), A_tilt(-tilt) A_pan(-pan) p_world, the axes
/// given as (point, unit direction).
template <typename T, typename PO, typename PN, typename TO, typename TN, typename P>
Vector3<T> camera_from_world(const Eigen::MatrixBase<PO>& pan_o, const Eigen::MatrixBase<PN>& pan_n,
                             const Eigen::MatrixBase<TO>& tilt_o, const Eigen::MatrixBase<TN>& tilt_n, const T& pan_rad,
                             const T& tilt_rad, const Eigen::MatrixBase<P>& p_world) {
  const Vector3<T> after_pan = turn_about_line<T>(pan_o, pan_n, T(-pan_rad), p_world);
  return turn_about_line<T>(tilt_o, tilt_n, T(-tilt_rad), after_pan);
}

/// A camera point at (pan, tilt) in the world, A_pan(pan) A_tilt(tilt) p_camera.
template <typename T, typename PO, typename PN, typename TO, typename TN, typename P>
Vector3<T> world_from_camera(const Eigen::MatrixBase<PO>& pan_o, const Eigen::MatrixBase<PN>& pan_n,
                             const Eigen::MatrixBase<TO>& tilt_o, const Eigen::MatrixBase<TN>& tilt_n, const T& pan_rad,
                             const T& tilt_rad, const Eigen::MatrixBase<P>& p_camera) {
  const Vector3<T> after_tilt = turn_about_line<T>(tilt_o, tilt_n, tilt_rad, p_camera);
  return turn_about_line<T>(pan_o, pan_n, pan_rad, after_tilt);
}

/// Normalised undistorted coordinates (x', y') to distorted (x'', y''); k: k1, k2, p1, p2, k3.
template <typename T>
Vector2<T> distort(const T* k, const T& x, const T& y) {
  const T& k1 = k[0];
  const T& k2 = k[1];
  const T& p1 = k[2];
  const T& p2 = k[3];
  const T& k3 = k[4];
  const T r2 = x * x + y * y;
  const T radial = T(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
  return Vector2<T>(x * radial + T(2) * p1 * x * y + p2 * (r2 + T(2) * x * x),
                    y * radial + p1 * (r2 + T(2) * y * y) + T(2) * p2 * x * y);
}

/// A camera-frame point to its pixel, by the intrinsics fx, fy, cx, cy and the distortion k.
template <typename T, typename P>
Vector2<T> project(const T& fx, const T& fy, const T& cx, const T& cy, const T* k, const Eigen::MatrixBase<P>& point_camera) {
  const Vector2<T> distorted = distort<T>(k, T(point_camera.x() / point_camera.z()), T(point_camera.y() / point_camera.z()));
  return Vector2<T>(fx * distorted.x() + cx, fy * distorted.y() + cy);
}

}  // namespace pantilt::detail
