// The held quantities' tests (not installed): for each quantity the bundle fit holds at its
// given value (the camera's intrinsics when held, k3 when not refined, the board's square
// size), what freeing it would do, by Rao's score test at the solution (FitCovariance::score);
// its columns of the Jacobian by central differences of the problem's residuals. And which of
// them, if any, a misfit is due to (culprit.hpp).
#pragma once

#include <ceres/ceres.h>

#include <optional>
#include <vector>

#include "covariance.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// The quantities a bundle fit holds: its camera block (fx, fy, cx, cy, k1, k2, p1, p2, k3; held
/// whole when `camera_dof` is 0, k3 alone when 8) and the board's scale against `square_m`.
struct HeldBlocks {
  double* camera = nullptr;
  int camera_dof = 0;
  double* board_scale = nullptr;
  double square_m = 0.0;
};

/// Each held quantity's test: the frame-clustered statistic (FitCovariance::score, each row's
/// frame in `row_frame`), or without enough frames the model-based one over `variance_factor`.
/// The problem's held blocks are perturbed and restored.
std::vector<HeldTest> test_held_quantities(ceres::Problem& problem, const FitCovariance& covariance,
                                           const HeldBlocks& held, double variance_factor,
                                           const std::vector<int>& row_frame);

/// A test beyond its degrees of freedom's chi-square quantile at 0.999.
double chi_square_limit(int dof);

}  // namespace pantilt::calib::detail
