/// @file pinhole_camera.hpp
/// OpenCV's pinhole camera with its 5-coefficient distortion (k1, k2, p1, p2, k3):
///   x' = X/Z, y' = Y/Z, r^2 = x'^2 + y'^2,
///   x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x'y' + p2 (r^2 + 2 x'^2),
///   y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x'y',
///   u = fx x'' + cx, v = fy y'' + cy.
/// Camera frame as OpenCV's: x right, y down, z forward; pixel centres at integer coordinates.
/// Unprojection inverts the distortion by Newton's method on the 2x2 map (to ~1e-14).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

namespace pantilt {

template <typename Scalar>
struct PinholeCamera {
  using Vector2 = Eigen::Matrix<Scalar, 2, 1>;
  using Vector3 = Eigen::Matrix<Scalar, 3, 1>;

  int width = 0;
  int height = 0;
  Scalar fx = Scalar(1);
  Scalar fy = Scalar(1);
  Scalar cx = Scalar(0);
  Scalar cy = Scalar(0);
  /// k1, k2, p1, p2, k3, in OpenCV's order.
  std::array<Scalar, 5> distortion{};

  /// Normalised undistorted coordinates (x', y') -> distorted (x'', y'').
  Vector2 distort(const Vector2& undistorted) const {
    const Scalar& x = undistorted.x();
    const Scalar& y = undistorted.y();
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const Scalar r2 = x * x + y * y;
    const Scalar radial = Scalar(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    return Vector2(x * radial + Scalar(2) * p1 * x * y + p2 * (r2 + Scalar(2) * x * x),
                   y * radial + p1 * (r2 + Scalar(2) * y * y) + Scalar(2) * p2 * x * y);
  }

  /// A point in the camera frame -> its pixel. Z must be positive for the result to mean much.
  Vector2 project(const Vector3& point_camera) const {
    const Vector2 distorted = distort(Vector2(point_camera.x() / point_camera.z(),
                                              point_camera.y() / point_camera.z()));
    return Vector2(fx * distorted.x() + cx, fy * distorted.y() + cy);
  }

  /// A pixel -> normalised undistorted coordinates (x', y'), so the ray is (x', y', 1).
  /// Newton's method on distort(x) = measured, halving a step that does not reduce the error
  /// (strong barrel distortion near the image corners makes full steps overshoot).
  Vector2 undistort_pixel(const Vector2& pixel) const {
    const Vector2 distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
    Vector2 estimate = distorted;  // the usual start: distortion is small near the centre
    Vector2 error = distort(estimate) - distorted;
    for (int iteration = 0; iteration < 50 && error.norm() > Scalar(1e-15); ++iteration) {
      const Vector2 step = distortion_jacobian(estimate).inverse() * error;
      Scalar fraction(1);
      for (int halving = 0; halving < 30; ++halving, fraction *= Scalar(0.5)) {
        const Vector2 candidate = estimate - fraction * step;
        const Vector2 candidate_error = distort(candidate) - distorted;
        if (candidate_error.norm() < error.norm()) {
          estimate = candidate;
          error = candidate_error;
          break;
        }
      }
    }
    return estimate;
  }

  /// The point at depth z_m (along the optical axis, as a depth camera reports) seen at pixel.
  Vector3 unproject(const Vector2& pixel, const Scalar& z_m) const {
    const Vector2 xy = undistort_pixel(pixel);
    return Vector3(xy.x() * z_m, xy.y() * z_m, z_m);
  }

  /// The unit direction of the ray through a pixel, in the camera frame.
  Vector3 ray(const Vector2& pixel) const {
    const Vector2 xy = undistort_pixel(pixel);
    return Vector3(xy.x(), xy.y(), Scalar(1)).normalized();
  }

  Vector2 principal_point() const { return Vector2(cx, cy); }

  /// d(distorted)/d(undistorted) at a normalised point.
  Eigen::Matrix<Scalar, 2, 2> distortion_jacobian(const Vector2& undistorted) const {
    const Scalar& x = undistorted.x();
    const Scalar& y = undistorted.y();
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const Scalar r2 = x * x + y * y;
    const Scalar radial = Scalar(1) + r2 * (k1 + r2 * (k2 + r2 * k3));
    const Scalar dradial_dr2 = k1 + r2 * (Scalar(2) * k2 + Scalar(3) * r2 * k3);
    Eigen::Matrix<Scalar, 2, 2> jacobian;
    jacobian(0, 0) = radial + Scalar(2) * x * x * dradial_dr2 + Scalar(2) * p1 * y + Scalar(6) * p2 * x;
    jacobian(0, 1) = Scalar(2) * x * y * dradial_dr2 + Scalar(2) * p1 * x + Scalar(2) * p2 * y;
    jacobian(1, 0) = Scalar(2) * x * y * dradial_dr2 + Scalar(2) * p1 * x + Scalar(2) * p2 * y;
    jacobian(1, 1) = radial + Scalar(2) * y * y * dradial_dr2 + Scalar(6) * p1 * y + Scalar(2) * p2 * x;
    return jacobian;
  }

  /// The empty string when the intrinsics are usable, else what is wrong.
  std::string invariant_violation() const {
    std::ostringstream problem;
    bool finite = std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy);
    for (const Scalar& k : distortion) finite = finite && std::isfinite(k);
    if (width <= 0 || height <= 0) {
      problem << "width and height must be positive (got " << width << " x " << height << ")";
    } else if (!finite) {
      problem << "fx, fy, cx, cy and the distortion coefficients must be finite numbers";
    } else if (!(fx > 0) || !(fy > 0)) {
      problem << "fx and fy must be positive (got " << fx << ", " << fy << ")";
    }
    return problem.str();
  }

  template <typename Other>
  PinholeCamera<Other> cast() const {
    PinholeCamera<Other> other;
    other.width = width;
    other.height = height;
    other.fx = Other(fx);
    other.fy = Other(fy);
    other.cx = Other(cx);
    other.cy = Other(cy);
    for (std::size_t i = 0; i < distortion.size(); ++i) other.distortion[i] = Other(distortion[i]);
    return other;
  }
};

using PinholeCamerad = PinholeCamera<double>;

}  // namespace pantilt
