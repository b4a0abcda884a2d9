// Whitening (not installed): each measured corner's residual turned into one of unit
// covariance by its noise, in 3D (its own covariance, or the noise model in the corner's ray
// basis) and in the image (its pixel covariance, or the detector's noise).
#pragma once

#include <Eigen/Core>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// Whitening matrix W (residual -> W residual has unit covariance) for a measured corner: from
/// its own covariance when it has one (W = L^-1, covariance = L L^T), else the noise model:
/// rgbd and learned in the corner's ray basis, its rows across, across, along the viewing ray
/// (so that each whitened residual row is one noise component's).
Eigen::Matrix3d whitening(const NoiseModel& noise, const CornerMeasurement& corner);

/// Rows: two unit directions across the ray to `measured_m` and the ray's (a rotation).
Eigen::Matrix3d ray_basis(const Eigen::Vector3d& measured_m);

/// W with W^T W = C^-1 for a corner's pixel covariance C: its own (CornerMeasurement), or the
/// detector's noise on each axis; a learned model's pixel sigma (NoiseComponents::lateral_px)
/// scales either: the own covariances are shaped to the input's pixel sigma, on average.
Eigen::Matrix2d pixel_whitening(const CornerMeasurement& c, const NoiseModel& noise);

}  // namespace pantilt::calib::detail
