// Shared pieces of the estimators (not installed).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/sweeps.hpp"

namespace pantilt::calib::detail {

/// Splits the frames into sweeps (core/sweeps.hpp) and checks the input; throws InputError naming the frame and the problem.
SweepSplit split_and_validate(const Input& input);

/// An axis as a line; the direction's sign is whatever the estimator found.
struct Line {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// The paper's closed form (Eq. 6 and 7) over `frames` (the sweep and the rest frame).
Line linear_axis(const Input& input, const std::vector<int>& frames);

/// The joint geometric fit of the same parameters (Ceres), started from `start`.
Line joint_axis(const Input& input, const std::vector<int>& frames, const Line& start, double robust_scale_sigma);

/// The angle by which each frame is turned about `line` relative to the rest frame (p_local =
/// A(-angle) p_world), from the mean turn of its corners.
std::vector<double> turn_angles(const Input& input, const std::vector<int>& frames, int rest, const Line& line);

/// Flips the line (and the angles) so that the angles grow with the pulses: the sign
/// convention (a larger pulse turns positively about the direction).
void orient(Line& line, std::vector<double>& angles, const std::vector<double>& pulses_us, double rest_us);

/// Whitening matrix W (residual -> W residual has unit covariance) for a measured corner: from
/// its own covariance when it has one (W = L^-1, covariance = L L^T), else the noise model:
/// rgbd and learned in the corner's ray basis, its rows across, across, along the viewing ray
/// (so that each whitened residual row is one noise component's).
Eigen::Matrix3d whitening(const NoiseModel& noise, const CornerMeasurement& corner);

/// Rows: two unit directions across the ray to `measured_m` and the ray's (a rotation).
Eigen::Matrix3d ray_basis(const Eigen::Vector3d& measured_m);

}  // namespace pantilt::calib::detail
