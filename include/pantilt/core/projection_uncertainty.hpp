/// @file projection_uncertainty.hpp
/// How well a calibration knows its camera, as mrcal reports it: the 1-sigma uncertainty of
/// projecting a fixed point of the world at rest (the camera frame at rest: pantilt's world) to
/// the image, from the covariance of the nine intrinsics (fx, fy, cx, cy, k1, k2, p1, p2, k3):
/// at each pixel the point the camera sees there, projected with the intrinsics' errors,
/// sqrt(trace(J C J^T)), J the 2 x 9 derivative of the projection (central differences).
#pragma once

#include <Eigen/Core>

#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt {

/// The uncertainty over a grid of pixels covering the image.
struct ProjectionUncertainty {
  /// 1-sigma (px, the RMS of the 2D error) at pixel (width * i / (columns - 1), height * j /
  /// (rows - 1)): sigma_px(j, i).
  Eigen::MatrixXd sigma_px;
  double rms_px = 0.0;  ///< over the grid
  double max_px = 0.0;
  Eigen::Vector2d worst_pixel = Eigen::Vector2d::Zero();
};

/// The 1-sigma projection uncertainty at `pixel` for intrinsics' covariance `covariance` (9 x 9,
/// OpenCV's order; rows and columns of held terms zero).
double projection_sigma_px(const PinholeCamera& camera, const Eigen::Matrix<double, 9, 9>& covariance,
                           const Eigen::Vector2d& pixel);

/// Over a columns x rows grid (33 x 19 by default, the benchmarks' grid); pixels where the lens
/// has no inverse are left out (NaN in the map).
ProjectionUncertainty projection_uncertainty(const PinholeCamera& camera, const Eigen::Matrix<double, 9, 9>& covariance,
                                             int columns = 33, int rows = 19);

}  // namespace pantilt
