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

/// The camera block's parameters (fx, fy, cx, cy, k1, k2, p1, p2, k3) a held quantity stands
/// for; none for the square size and the rest pulse.
std::vector<int> camera_parameters(HeldQuantity quantity);

/// What a bundle fit with these options holds, in the order they are tested: the camera's
/// parameters but those Intrinsics::refine frees (all but k3, and k3 with refine_k3), then the
/// board's square size. The one rule for the fit (which camera parameters it frees), the tests
/// and the culprit search.
std::vector<HeldQuantity> held_quantities(const Options& options);

/// The blocks the held quantities live in: the camera's, and the board's scale against
/// `square_m`.
struct HeldBlocks {
  double* camera = nullptr;
  double* board_scale = nullptr;
  double square_m = 0.0;
};

/// Each of `quantities`' test: the frame-clustered statistic (FitCovariance::score, each row's
/// frame in `row_frame`), or without enough frames the model-based one over `variance_factor`.
/// The problem's held blocks are perturbed and restored.
std::vector<HeldTest> test_held_quantities(ceres::Problem& problem, const FitCovariance& covariance,
                                           const std::vector<HeldQuantity>& quantities, const HeldBlocks& held,
                                           double variance_factor, const std::vector<int>& row_frame);

/// A test beyond its degrees of freedom's chi-square quantile at 0.999.
double chi_square_limit(int dof);

}  // namespace pantilt::calib::detail
