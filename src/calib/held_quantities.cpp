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

std::vector<int> camera_parameters(HeldQuantity quantity) {
  switch (quantity) {
    case HeldQuantity::focal_length: return {0, 1};
    case HeldQuantity::principal_point: return {2, 3};
    case HeldQuantity::radial_distortion: return {4, 5};
    case HeldQuantity::tangential_distortion: return {6, 7};
    case HeldQuantity::k3: return {8};
    case HeldQuantity::square_size:
    case HeldQuantity::rest_pulse: break;
  }
  return {};
}

std::vector<HeldQuantity> held_quantities(const Options& options) {
  std::vector<HeldQuantity> held;
  if (options.intrinsics == Intrinsics::fixed) {
    held = {HeldQuantity::focal_length, HeldQuantity::principal_point, HeldQuantity::radial_distortion,
            HeldQuantity::tangential_distortion};
  }
  if (options.intrinsics == Intrinsics::fixed || !options.refine_k3) held.push_back(HeldQuantity::k3);
  held.push_back(HeldQuantity::square_size);
  return held;
}

std::vector<HeldTest> test_held_quantities(ceres::Problem& problem, const FitCovariance& covariance,
                                           const std::vector<HeldQuantity>& quantities, const HeldBlocks& held,
                                           double variance_factor, const std::vector<int>& row_frame) {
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
  for (const HeldQuantity quantity : quantities) {
    if (quantity == HeldQuantity::square_size) {
      double* scale = held.board_scale;
      const Eigen::VectorXd square = column(problem, covariance.rows_kept(), 1e-6, [scale](double t) { *scale = 1.0 + t; });
      test(quantity, {square}, {held.square_m}, [&](std::size_t, double step, double sigma) {
        return std::pair{held.square_m * (1 + step), held.square_m * sigma};
      });
    } else if (quantity == HeldQuantity::focal_length) {
      // fx and fy scaled together (their ratio held), in relative units.
      const double fx = k[0];
      const double fy = k[1];
      const Eigen::VectorXd focal = column(problem, covariance.rows_kept(), 1e-6, [&](double t) {
        k[0] = fx * (1 + t);
        k[1] = fy * (1 + t);
      });
      test(quantity, {focal}, {fx, fy}, [&](std::size_t i, double step, double sigma) {
        const double value = i == 0 ? fx : fy;
        return std::pair{value * (1 + step), value * sigma};
      });
    } else {
      // Each parameter's own column, by a step to its scale (pixels, distortion terms).
      const std::vector<int> indices = camera_parameters(quantity);
      std::vector<Eigen::VectorXd> columns;
      std::vector<double> given;
      for (const int i : indices) {
        const double start = k[i];
        const double h = i < 4 ? 1e-3 : i == 6 || i == 7 ? 1e-7 : 1e-6;
        columns.push_back(column(problem, covariance.rows_kept(), h, [&, i, start](double t) { k[i] = start + t; }));
        given.push_back(start);
      }
      test(quantity, columns, given, [&](std::size_t i, double step, double sigma) {
        return std::pair{k[indices[i]] + step, sigma};
      });
    }
  }
  return tests;
}

}  // namespace pantilt::calib::detail
