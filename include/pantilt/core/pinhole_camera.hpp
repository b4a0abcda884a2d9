/// @file pinhole_camera.hpp
/// OpenCV's pinhole camera with its 5-coefficient distortion (k1, k2, p1, p2, k3), the model
/// written once in the geometry kernel (core/detail/geometry.hpp, which the bundle fit's cost
/// functions share): x' = X/Z, y' = Y/Z, x'' = distort(x', y'), u = fx x'' + cx, v = fy y'' + cy.
/// Camera frame as OpenCV's: x right, y down, z forward; pixel centres at integer coordinates.
/// Unprojection inverts the distortion by Newton's method on the 2x2 map (to ~1e-14); where
/// it cannot (beyond a fold of the lens' map), try_ray says so.
#pragma once

#include <Eigen/Core>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <tuple>
#include <utility>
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

  /// A pixel -> normalised undistorted coordinates (x', y'), so the ray is (x', y', 1): the
  /// best estimate even where the distortion has no inverse (see try_undistort_pixel).
  Vector2 undistort_pixel(const Vector2& pixel) const { return newton_undistort(pixel).first; }

  /// As undistort_pixel, or nothing where the distortion cannot be inverted at that pixel:
  /// Newton did not reach it to 1e-6 px, or reached a false solution beyond a fold of the
  /// lens' map (the map's Jacobian not positive definite somewhere between the centre and it,
  /// checked at 16 points, or the point on the other side of the centre).
  std::optional<Vector2> try_undistort_pixel(const Vector2& pixel) const {
    const auto [estimate, error] = newton_undistort(pixel);
    const double error_px = std::hypot(error.x() * fx, error.y() * fy);
    if (!(error_px <= 1e-6)) return std::nullopt;
    const Vector2 distorted((pixel.x() - cx) / fx, (pixel.y() - cy) / fy);
    if (estimate.dot(distorted) < 0.0) return std::nullopt;
    constexpr int kChecks = 16;
    for (int i = 1; i <= kChecks; ++i) {
      if (!(distortion_jacobian(estimate * (double(i) / kChecks)).determinant() > 0.0)) return std::nullopt;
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

  /// As ray, or nothing where the distortion cannot be inverted at that pixel.
  std::optional<Vector3> try_ray(const Vector2& pixel) const {
    const std::optional<Vector2> xy = try_undistort_pixel(pixel);
    if (!xy) return std::nullopt;
    return Vector3(xy->x(), xy->y(), 1.0).normalized();
  }

  Vector2 principal_point() const { return Vector2(cx, cy); }

  /// The same lens with its image scaled by `factor` (a sensor read out binned, or a test
  /// rendering fewer pixels): sizes rounded down, focal lengths scaled, the principal point
  /// scaled about the pixel grid's corner (pixel centres at integers), distortion unchanged.
  PinholeCamera resized(double factor) const {
    PinholeCamera c = *this;
    c.width = int(width * factor);
    c.height = int(height * factor);
    c.fx = fx * factor;
    c.fy = fy * factor;
    c.cx = (cx + 0.5) * factor - 0.5;
    c.cy = (cy + 0.5) * factor - 0.5;
    return c;
  }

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

  /// What is wrong with a camera, by field ("fx", "distortion", ...); the one check of a
  /// camera, whatever file it comes from.
  struct Problem {
    std::string field;
    std::string what;
  };

  /// The first problem, or nothing when the intrinsics are usable: a positive size; finite
  /// numbers; fx and fy from 1e-3 px to 100 image sides (a field of view of 0.6 deg); the
  /// principal point within an image side of the image; and a lens map that is invertible over
  /// the whole image and within a factor 3 of the pinhole's there (kLensScaleMax): every
  /// pixel of a grid over it, border and corners included, has one undistorted point, with no
  /// fold of the map between it and the centre. Beyond that the 5-term model describes no real
  /// lens: a pixel would have no ray, or two.
  std::optional<Problem> problem() const {
    std::ostringstream what;
    const auto found = [&](const char* field) { return Problem{field, what.str()}; };
    if (width <= 0 || height <= 0) {
      what << "width and height must be positive (got " << width << " x " << height << ")";
      return found(width <= 0 ? "width" : "height");
    }
    const double side = std::max(width, height);
    for (const auto& [name, value] : {std::pair{"fx", fx}, std::pair{"fy", fy}}) {
      if (!(value >= 1e-3 && value <= 100.0 * side)) {
        what << "is " << value << "; it must lie within 0.001.." << 100.0 * side << " (px: up to 100 image sides)";
        return found(name);
      }
    }
    for (const auto& [name, value, size] : {std::tuple{"cx", cx, width}, std::tuple{"cy", cy, height}}) {
      if (!(value >= -size && value <= 2.0 * size)) {
        what << "is " << value << "; it must lie within " << -size << ".." << 2 * size
             << " (px: within an image side of the image)";
        return found(name);
      }
    }
    for (const double k : distortion) {
      if (!std::isfinite(k)) {
        what << "the coefficients must be finite numbers";
        return found("distortion");
      }
    }
    if (distortion == std::array<double, 5>{}) return std::nullopt;
    constexpr int kSteps = 16;
    for (int i = 0; i <= kSteps; ++i) {
      for (int j = 0; j <= kSteps; ++j) {
        const Vector2 pixel((width - 1) * double(i) / kSteps, (height - 1) * double(j) / kSteps);
        if (const std::string fault = lens_fault(pixel); !fault.empty()) {
          what << "(k1 k2 p1 p2 k3 = " << distortion[0] << " " << distortion[1] << " " << distortion[2] << " "
               << distortion[3] << " " << distortion[4] << ") " << fault << " at pixel (" << pixel.x() << ", "
               << pixel.y() << "): no lens does that within the image; are the coefficients in OpenCV's order and "
               << "for this image size?";
          return found("distortion");
        }
      }
    }
    return std::nullopt;
  }

  /// The empty string when the intrinsics are usable, else "field: what is wrong".
  std::string invariant_violation() const {
    const std::optional<Problem> found = problem();
    return found ? found->field + ": " + found->what : std::string();
  }

  /// How far the lens may scale a ray's distance from the centre, either way (problem()).
  static constexpr double kLensScaleMax = 3.0;

 private:
  /// Newton's method on distort(x) = measured, halving a step that does not reduce the error
  /// (strong barrel distortion near the image corners makes full steps overshoot). Returns the
  /// estimate and its remaining error (normalised coordinates).
  std::pair<Vector2, Vector2> newton_undistort(const Vector2& pixel) const {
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
    return {estimate, error};
  }

  /// What is wrong with the lens map at one pixel ("" when nothing): no inverse (a fold
  /// between the centre and it), or a scale beyond kLensScaleMax.
  std::string lens_fault(const Vector2& pixel) const {
    const std::optional<Vector2> undistorted = try_undistort_pixel(pixel);
    if (!undistorted) return "has no inverse (the lens' map folds over before it)";
    const double radius = undistorted->norm();
    if (radius > 1e-6) {
      const double scale = distort(*undistorted).norm() / radius;
      if (!(scale <= kLensScaleMax && scale >= 1.0 / kLensScaleMax)) {
        std::ostringstream text;
        text << "scales the distance from the centre by " << scale << " (more than " << kLensScaleMax << " either way)";
        return text.str();
      }
    }
    return "";
  }
};

}  // namespace pantilt
