// The held quantities' tests (held_quantities.hpp).
#include "held_quantities.hpp"

#include <cmath>

namespace pantilt::calib::detail {
namespace {

/// The problem's residuals (whitened, without the robust loss), in its order, the rows the
/// trimmed covariance leaves out set to zero.
Eigen::VectorXd residuals_of(ceres::Problem& problem, const std::vector<bool>& kept) {
  ceres::Problem::EvaluateOptions options;
  options.apply_loss_function = false;
  std::vector<double> r;
  problem.Evaluate(options, nullptr, &r, nullptr, nullptr);
  for (std::size_t i = 0; i < r.size(); ++i) {
    if (!kept[i]) r[i] = 0.0;
  }
  return Eigen::Map<const Eigen::VectorXd>(r.data(), Eigen::Index(r.size()));
}

/// The residuals' derivative along a direction of the held values: `move(t)` sets them to the
/// given values moved by t along it (0 restores them); central differences of step h.
template <typename Move>
Eigen::VectorXd column(ceres::Problem& problem, const std::vector<bool>& kept, double h, Move move) {
  move(h);
  const Eigen::VectorXd plus = residuals_of(problem, kept);
  move(-h);
  const Eigen::VectorXd minus = residuals_of(problem, kept);
  move(0.0);
  return (plus - minus) / (2 * h);
}

}  // namespace

double chi_square_limit(int dof) {
  // The chi-square's quantile at 0.999: 10.83 for one degree of freedom, -2 ln 0.001 = 13.82
  // for two, 16.27 for three. (The frame-clustered statistic's tails are Hotelling's, a little
  // heavier: 12.7 for one over 40 frames; the share a misfit must explain guards the rest.)
  switch (dof) {
    case 1: return 10.83;
    case 2: return 13.82;
    default: return 16.27;
  }
}

std::vector<HeldTest> test_held_quantities(ceres::Problem& problem, const FitCovariance& covariance,
                                           const HeldBlocks& held, double variance_factor,
                                           const std::vector<int>& row_frame) {
  const Eigen::Map<const Eigen::VectorXd> r(covariance.residuals().data(), Eigen::Index(covariance.residuals().size()));
  const double squares = r.squaredNorm();
  std::vector<HeldTest> tests;
  // One quantity: its parameters' columns, its given values, and how a step of each parameter
  // (and its sigma) gives the value the data suggest.
  const auto test = [&](HeldQuantity quantity, const std::vector<Eigen::VectorXd>& columns, std::vector<double> given,
                        const auto& suggested_of) {
    Eigen::MatrixXd c(r.size(), Eigen::Index(columns.size()));
    for (std::size_t i = 0; i < columns.size(); ++i) c.col(Eigen::Index(i)) = columns[i];
    const FitCovariance::Score score = covariance.score(c, row_frame);
    // A quantity the data cannot see (the square's size without depths: the whole rig scales
    // with it) has no information left once the free parameters have taken theirs: no test.
    if (!(score.step_covariance.diagonal().minCoeff() > 0.0) ||
        !(score.step_covariance.inverse().diagonal().minCoeff() > 1e-9 * c.colwise().squaredNorm().maxCoeff())) {
      return;
    }
    HeldTest t;
    t.quantity = quantity;
    t.dof = int(columns.size());
    t.statistic = std::isfinite(score.clustered_statistic) ? score.clustered_statistic : score.decrease / variance_factor;
    t.explained = squares > 0.0 ? std::min(1.0, score.decrease / squares) : 0.0;
    t.given = given;
    for (std::size_t i = 0; i < columns.size(); ++i) {
      const auto [value, sigma] = suggested_of(i, score.step[Eigen::Index(i)],
                                               std::sqrt(score.step_covariance(Eigen::Index(i), Eigen::Index(i)) * variance_factor));
      t.suggested.push_back(value);
      t.sigma.push_back(sigma);
    }
    tests.push_back(t);
  };
  double* k = held.camera;
  const auto parameter = [&](int i, double h) {
    const double start = k[i];
    return column(problem, covariance.rows_kept(), h, [&, start](double t) { k[i] = start + t; });
  };
  const auto absolute = [&](const std::vector<int>& indices) {
    return [&, indices](std::size_t i, double step, double sigma) { return std::pair{k[indices[i]] + step, sigma}; };
  };
  if (held.camera != nullptr && held.camera_dof == 0) {
    // The focal length: fx and fy scaled together (their ratio held), in relative units.
    const double fx = k[0];
    const double fy = k[1];
    const Eigen::VectorXd focal = column(problem, covariance.rows_kept(), 1e-6, [&](double t) {
      k[0] = fx * (1 + t);
      k[1] = fy * (1 + t);
    });
    test(HeldQuantity::focal_length, {focal}, {fx, fy}, [&](std::size_t i, double step, double sigma) {
      const double value = i == 0 ? fx : fy;
      return std::pair{value * (1 + step), value * sigma};
    });
    test(HeldQuantity::principal_point, {parameter(2, 1e-3), parameter(3, 1e-3)}, {k[2], k[3]}, absolute({2, 3}));
    test(HeldQuantity::radial_distortion, {parameter(4, 1e-6), parameter(5, 1e-6)}, {k[4], k[5]}, absolute({4, 5}));
    test(HeldQuantity::tangential_distortion, {parameter(6, 1e-7), parameter(7, 1e-7)}, {k[6], k[7]}, absolute({6, 7}));
    test(HeldQuantity::k3, {parameter(8, 1e-6)}, {k[8]}, absolute({8}));
  } else if (held.camera != nullptr && held.camera_dof == 8) {
    // Refined but for k3, which its manifold holds: its column by differences all the same.
    test(HeldQuantity::k3, {parameter(8, 1e-6)}, {k[8]}, absolute({8}));
  }
  if (held.board_scale != nullptr) {
    double* scale = held.board_scale;
    const Eigen::VectorXd square = column(problem, covariance.rows_kept(), 1e-6, [scale](double t) { *scale = 1.0 + t; });
    test(HeldQuantity::square_size, {square}, {held.square_m}, [&](std::size_t, double step, double sigma) {
      return std::pair{held.square_m * (1 + step), held.square_m * sigma};
    });
  }
  return tests;
}

}  // namespace pantilt::calib::detail
