// The camera's projection uncertainty over the image (projection_uncertainty.hpp).
#include "pantilt/core/projection_uncertainty.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace pantilt {
namespace {

/// The camera with intrinsic k (OpenCV's order) moved by `step`.
PinholeCamera moved(PinholeCamera camera, int k, double step) {
  double* terms[9] = {&camera.fx, &camera.fy, &camera.cx, &camera.cy, &camera.distortion[0], &camera.distortion[1],
                      &camera.distortion[2], &camera.distortion[3], &camera.distortion[4]};
  *terms[k] += step;
  return camera;
}

}  // namespace

double projection_sigma_px(const PinholeCamera& camera, const Eigen::Matrix<double, 9, 9>& covariance,
                           const Eigen::Vector2d& pixel) {
  const std::optional<Eigen::Vector3d> ray = camera.try_ray(pixel);
  if (!ray) return std::nan("");
  Eigen::Matrix<double, 2, 9> jacobian;
  for (int k = 0; k < 9; ++k) {
    // Steps of about 1e-6 of each term's scale: pixels for fx..cy, units for the distortion.
    const double step = k < 4 ? 1e-4 : 1e-7;
    jacobian.col(k) = (moved(camera, k, step).project(*ray) - moved(camera, k, -step).project(*ray)) / (2 * step);
  }
  return std::sqrt(std::max(0.0, (jacobian * covariance * jacobian.transpose()).trace()));
}

ProjectionUncertainty projection_uncertainty(const PinholeCamera& camera, const Eigen::Matrix<double, 9, 9>& covariance,
                                             int columns, int rows) {
  ProjectionUncertainty u;
  u.sigma_px.resize(rows, columns);
  double sum = 0.0;
  int n = 0;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < columns; ++i) {
      // Inside the image by a hair at its edges, where the pixel centres' range ends.
      const Eigen::Vector2d pixel(std::min(camera.width * double(i) / (columns - 1), camera.width - 0.5),
                                  std::min(camera.height * double(j) / (rows - 1), camera.height - 0.5));
      const double sigma = projection_sigma_px(camera, covariance, pixel);
      u.sigma_px(j, i) = sigma;
      if (!std::isfinite(sigma)) continue;
      sum += sigma * sigma;
      ++n;
      if (sigma > u.max_px) {
        u.max_px = sigma;
        u.worst_pixel = pixel;
      }
    }
  }
  u.rms_px = n > 0 ? std::sqrt(sum / n) : std::nan("");
  return u;
}

}  // namespace pantilt
