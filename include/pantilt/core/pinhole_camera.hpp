/// @file pinhole_camera.hpp
/// OpenCV's pinhole camera with its 5-coefficient distortion (k1, k2, p1, p2, k3), the model
/// written once in the geometry kernel (core/detail/geometry.hpp, which the bundle fit's cost
/// functions share): x' = X/Z, y' = Y/Z, x'' = distort(x', y'), u = fx x'' + cx, v = fy y'' + cy.
/// Camera frame as OpenCV's: x right, y down, z forward; pixel centres at integer coordinates.
/// Unprojection inverts the distortion by Newton's method on the 2x2 map (to ~1e-14).
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "pantilt/core/detail/geometry.hpp"

namespace pantilt {

struct PinholeCamera {
  using Vector2 = Eigen::Vector2d;
  using Vector3 = Eigen::Vector3d;

  int width = 0;
  int height = 0;
  double fx = 1.0;
  double fy = 1.0;
  double cx = 0.0;
  double cy = 0.0;
  /// k1, k2, p1, p2, k3, in OpenCV's order.
  std::array<double, 5> distortion{};

  /// Normalised undistorted coordinates (x', y') -> distorted (x'', y'').
  Vector2 distort(const Vector2& undistorted) const {
    return detail::distort(distortion.data(), undistorted.x(), undistorted.y());
  }

  /// A point in the camera frame -> its pixel. Z must be positive for the result to mean much.
  Vector2 project(const Vector3& point_camera) const {
    return detail::project(fx, fy, cx, cy, distortion.data(), point_camera);
  }

  /// A pixel -> normalised undistorted coordinates (x', y'), so the ray is (x', y', 1).
  /// Newton's method on distort(x) = measured, halving a step that does not reduce the error
  /// (strong barrel distortion near the image corners makes full steps overshoot).
  Vector2 undistort_pixel(const Vector2& pixel) const {
    const Vector2 distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
    Vector2 estimate = distorted;  // the usual start: distortion is small near the centre
    Vector2 error = distort(estimate) - distorted;
    for (int iteration = 0; iteration < 50 && error.norm() > 1e-15; ++iteration) {
      const Vector2 step = distortion_jacobian(estimate).inverse() * error;
      double fraction = 1.0;
      for (int halving = 0; halving < 30; ++halving, fraction *= 0.5) {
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
  Vector3 unproject(const Vector2& pixel, double z_m) const {
    const Vector2 xy = undistort_pixel(pixel);
    return Vector3(xy.x() * z_m, xy.y() * z_m, z_m);
  }

  /// The unit direction of the ray through a pixel, in the camera frame.
  Vector3 ray(const Vector2& pixel) const {
    const Vector2 xy = undistort_pixel(pixel);
    return Vector3(xy.x(), xy.y(), 1.0).normalized();
  }

  Vector2 principal_point() const { return Vector2(cx, cy); }

  /// d(distorted)/d(undistorted) at a normalised point.
  Eigen::Matrix2d distortion_jacobian(const Vector2& undistorted) const {
    const double x = undistorted.x();
    const double y = undistorted.y();
    const auto& [k1, k2, p1, p2, k3] = distortion;
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double dradial_dr2 = k1 + r2 * (2.0 * k2 + 3.0 * r2 * k3);
    Eigen::Matrix2d jacobian;
    jacobian(0, 0) = radial + 2.0 * x * x * dradial_dr2 + 2.0 * p1 * y + 6.0 * p2 * x;
    jacobian(0, 1) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 0) = 2.0 * x * y * dradial_dr2 + 2.0 * p1 * x + 2.0 * p2 * y;
    jacobian(1, 1) = radial + 2.0 * y * y * dradial_dr2 + 6.0 * p1 * y + 2.0 * p2 * x;
    return jacobian;
  }

  /// The empty string when the intrinsics are usable, else what is wrong.
  std::string invariant_violation() const {
    std::ostringstream problem;
    bool finite = std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) && std::isfinite(cy);
    for (double k : distortion) finite = finite && std::isfinite(k);
    if (width <= 0 || height <= 0) {
      problem << "width and height must be positive (got " << width << " x " << height << ")";
    } else if (!finite) {
      problem << "fx, fy, cx, cy and the distortion coefficients must be finite numbers";
    } else if (!(fx > 0) || !(fy > 0)) {
      problem << "fx and fy must be positive (got " << fx << ", " << fy << ")";
    }
    return problem.str();
  }

};

}  // namespace pantilt
