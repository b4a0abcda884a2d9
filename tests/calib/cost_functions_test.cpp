// The rigid fit's pieces against references: the analytic Jacobians of RigidCornerResidual
// and ServoMapResidual against numeric differentiation (ceres::GradientChecker, through the lines' manifold), and
// FitCovariance's blockwise inverse against ceres::Covariance, over random rigs.
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/gradient_checker.h>
#include <ceres/line_manifold.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "../../src/calib/cost_functions.hpp"
#include "../../src/calib/covariance.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::calib::detail {
namespace {

Eigen::Vector3d random_vector(sim::Rng& rng, double scale) {
  return Eigen::Vector3d(sim::uniform(rng, -scale, scale), sim::uniform(rng, -scale, scale),
                         sim::uniform(rng, -scale, scale));
}

/// A line as (origin, unit direction), the layout the cost function reads.
std::vector<double> random_line(sim::Rng& rng) {
  const Eigen::Vector3d origin = random_vector(rng, 0.2);
  const Eigen::Vector3d direction = random_vector(rng, 1.0).normalized();
  return {origin.x(), origin.y(), origin.z(), direction.x(), direction.y(), direction.z()};
}

Eigen::Matrix3d random_whitening(sim::Rng& rng) {
  const Eigen::Matrix3d m = Eigen::Matrix3d::Identity() * 500.0 + 100.0 * Eigen::Matrix3d::Random();
  (void)rng;
  return m * m.transpose() / 500.0;  // symmetric positive definite, ~1/mm
}

TEST(RigidCornerResidual, AnalyticJacobianEqualsNumericOverRandomRigs) {
  sim::Rng rng(20261213);
  ceres::LineManifold<3> line_manifold;
  const std::vector<const ceres::Manifold*> manifolds{&line_manifold, &line_manifold, nullptr, nullptr, nullptr};
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> pan = random_line(rng);
    std::vector<double> tilt = random_line(rng);
    double pan_rad = sim::uniform(rng, -1.5, 1.5);
    double tilt_rad = sim::uniform(rng, -1.5, 1.5);
    Eigen::Vector3d world = random_vector(rng, 0.5) + Eigen::Vector3d(0, 0, 1);
    const std::unique_ptr<ceres::CostFunction> cost(
        RigidCornerResidual::Create(random_vector(rng, 0.5), random_whitening(rng)));
    const ceres::GradientChecker checker(cost.get(), &manifolds, ceres::NumericDiffOptions{});
    const std::vector<double*> parameters{pan.data(), tilt.data(), &pan_rad, &tilt_rad, world.data()};
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters.data(), 1e-6, &results)) << "trial " << trial << ": " << results.error_log;
  }
}

// Lines and curves of 1 to 4 terms, every approach.
TEST(ServoMapResidual, AnalyticJacobianEqualsNumeric) {
  sim::Rng rng(3);
  for (int trial = 0; trial < 100; ++trial) {
    const int terms = trial % 5;
    double angle = sim::uniform(rng, -1.0, 1.0);
    double gain = sim::uniform(rng, 1e-3, 2e-3);
    double backlash = sim::uniform(rng, 0, 5);
    std::vector<double> curve(std::size_t(std::max(terms, 1)));
    for (double& c : curve) c = sim::uniform(rng, -0.03, 0.03);
    const double scale = sim::uniform(rng, 200, 900);
    // Pulses from rest a third of the scale to the whole of it, either side: the curve's
    // columns then stay well above numeric differentiation's noise.
    const double from_rest = (trial % 2 ? 1.0 : -1.0) * sim::uniform(rng, 0.3, 1.0) * scale;
    const std::unique_ptr<ceres::CostFunction> cost(
        ServoMapResidual::Create(from_rest, trial % 3 - 1.0, sim::uniform(rng, 1e-4, 1e-2), scale, terms));
    const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
    const ceres::GradientChecker checker(cost.get(), no_manifolds, ceres::NumericDiffOptions{});
    std::vector<double*> parameters{&angle, &gain, &backlash};
    if (terms > 0) parameters.push_back(curve.data());
    ceres::GradientChecker::ProbeResults results;
    EXPECT_TRUE(checker.Probe(parameters.data(), 1e-7, &results)) << "terms " << terms << ": " << results.error_log;
  }
}

TEST(FitCovariance, EqualsCeresCovarianceOnRandomRigidProblems) {
  sim::Rng rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<double> pan = random_line(rng);
    std::vector<double> tilt = random_line(rng);
    std::vector<double> pan_angles(6), tilt_angles(5);
    for (double& a : pan_angles) a = sim::uniform(rng, -0.8, 0.8);
    for (double& a : tilt_angles) a = sim::uniform(rng, -0.8, 0.8);
    std::vector<Eigen::Vector3d> corners(8);
    for (Eigen::Vector3d& c : corners) c = random_vector(rng, 0.3) + Eigen::Vector3d(0, 0, 1);
    ceres::Problem problem;
    // Frames: every pan angle with the first tilt angle held (the rest), every tilt angle with
    // the first pan angle held, and one mixed frame, so that the angle block is not diagonal.
    const auto add_frame = [&](double* pan_rad, double* tilt_rad) {
      for (Eigen::Vector3d& c : corners) {
        problem.AddResidualBlock(RigidCornerResidual::Create(random_vector(rng, 0.5), random_whitening(rng)), nullptr,
                                 pan.data(), tilt.data(), pan_rad, tilt_rad, c.data());
      }
    };
    for (double& a : pan_angles) add_frame(&a, &tilt_angles[0]);
    for (double& a : tilt_angles) add_frame(&pan_angles[0], &a);
    add_frame(&pan_angles[3], &tilt_angles[2]);
    problem.SetParameterBlockConstant(&pan_angles[0]);
    problem.SetParameterBlockConstant(&tilt_angles[0]);
    problem.SetManifold(pan.data(), new ceres::LineManifold<3>);
    problem.SetManifold(tilt.data(), new ceres::LineManifold<3>);

    std::vector<double*> angles;
    for (std::size_t i = 1; i < pan_angles.size(); ++i) angles.push_back(&pan_angles[i]);
    for (std::size_t i = 1; i < tilt_angles.size(); ++i) angles.push_back(&tilt_angles[i]);
    std::vector<double*> kept{pan.data(), tilt.data()};
    for (Eigen::Vector3d& c : corners) kept.push_back(c.data());
    const FitCovariance ours(problem, angles, kept);

    ceres::Covariance::Options options;
    options.algorithm_type = ceres::DENSE_SVD;
    ceres::Covariance reference(options);
    std::vector<std::pair<const double*, const double*>> blocks{{pan.data(), pan.data()}, {tilt.data(), tilt.data()},
                                                                {corners[2].data(), corners[2].data()}};
    for (const double* a : angles) {
      for (const double* b : angles) blocks.emplace_back(a, b);
    }
    ASSERT_TRUE(reference.Compute(blocks, &problem));
    for (const double* block : {pan.data(), tilt.data(), corners[2].data()}) {
      const int size = problem.ParameterBlockSize(block);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> expected(size, size);
      reference.GetCovarianceBlock(block, block, expected.data());
      const Eigen::MatrixXd got = ours.kept_block(block);
      EXPECT_LT((got - expected).norm(), 1e-8 * expected.norm()) << "trial " << trial << "\n" << got << "\n" << expected;
    }
    const Eigen::Index n = Eigen::Index(angles.size());
    Eigen::MatrixXd expected(n, n);
    for (Eigen::Index i = 0; i < n; ++i) {
      for (Eigen::Index j = 0; j < n; ++j) reference.GetCovarianceBlock(angles[std::size_t(i)], angles[std::size_t(j)], &expected(i, j));
    }
    const Eigen::MatrixXd got = ours.eliminated_quadratic(Eigen::MatrixXd::Identity(n, n));
    EXPECT_LT((got - expected).norm(), 1e-8 * expected.norm()) << "trial " << trial;
    EXPECT_LT((ours.eliminated_variances() - expected.diagonal()).norm(), 1e-8 * expected.diagonal().norm());
  }
}

/// y_i = a x_i + b + c z_i + noise: a is the eliminated block, b the kept one, c held at 0.
struct LineResidual {
  LineResidual(double x, double y, double z) : x_(x), y_(y), z_(z) {}
  template <typename T>
  bool operator()(const T* const a, const T* const b, const T* const c, T* residual) const {
    residual[0] = T(y_) - (a[0] * T(x_) + b[0] + c[0] * T(z_));
    return true;
  }
  double x_, y_, z_;
};

/// The line y = a x + b + c z fitted with c held at 0: its problem (a and b solved) and c's
/// column of the residuals' Jacobian.
struct HeldLineFit {
  double a = 0.0, b = 0.0, c = 0.0;
  ceres::Problem problem;
  ceres::Solver::Options options;
  double held_cost = 0.0;  ///< Ceres' cost, half the sum of squares
  Eigen::VectorXd column;

  HeldLineFit(const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& z) {
    for (std::size_t i = 0; i < x.size(); ++i) {
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<LineResidual, 1, 1, 1, 1>(new LineResidual(x[i], y[i], z[i])),
                               nullptr, &a, &b, &c);
    }
    problem.SetParameterBlockConstant(&c);
    options.function_tolerance = options.gradient_tolerance = options.parameter_tolerance = 1e-14;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    held_cost = summary.final_cost;
    column.resize(Eigen::Index(x.size()));
    for (std::size_t i = 0; i < x.size(); ++i) column[Eigen::Index(i)] = -z[i];  // d residual / d c
  }
};

// The score test (FitCovariance::score) of a held parameter in a linear problem, where it is
// exact: the decrease equals the refit's (freeing the parameter), the step its estimate; and
// under the null, over many draws, a chi-square of one degree of freedom (mean 1).
TEST(FitCovariance, TheScoreTestIsTheRefitsDecreaseAndAChiSquareUnderTheNull) {
  sim::Rng rng(11);
  double sum = 0.0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    const double c_true = trial < 10 ? 0.3 : 0.0;
    std::vector<double> x, y, z;
    for (int i = 0; i < 40; ++i) {
      x.push_back(sim::uniform(rng, -1, 1));
      z.push_back(sim::uniform(rng, -1, 1) + 0.5 * x.back());
      y.push_back(2.0 * x.back() - 1.0 + c_true * z.back() + sim::normal(rng, 1.0));
    }
    HeldLineFit fit(x, y, z);
    const FitCovariance covariance(fit.problem, {&fit.a}, {&fit.b});
    const FitCovariance::Score score = covariance.score(fit.column);
    fit.problem.SetParameterBlockVariable(&fit.c);
    ceres::Solver::Summary summary;
    ceres::Solve(fit.options, &fit.problem, &summary);
    EXPECT_NEAR(score.decrease, 2 * (fit.held_cost - summary.final_cost), 1e-6 * (1 + score.decrease)) << trial;
    EXPECT_NEAR(score.step[0], fit.c, 1e-6) << trial;
    if (trial >= 10) sum += score.decrease;
  }
  // The mean of 390 chi-squares of one degree of freedom: 1 +- 0.07.
  EXPECT_NEAR(sum / (kTrials - 10), 1.0, 0.25);
}

// The frame-clustered score statistic where errors are shared within clusters (a frame's
// corners): 20 clusters of 4 points, each cluster's errors sharing an offset (sigma 1, beside
// 0.5 of their own) and the held column nearly constant within a cluster. The model-based
// statistic (the decrease over the reduced chi-square, which takes the shared errors for
// independent ones) runs far beyond its chi-square; the clustered one keeps its mean, that of
// Hotelling's T^2 over 20 clusters, (G - 1) / (G - 3) = 1.12 (+- 0.1 over 400 draws).
TEST(FitCovariance, TheClusteredScoreStatisticIsAChiSquareWhateverTheErrorsCorrelationInAFrame) {
  sim::Rng rng(12);
  double model_sum = 0.0;
  double clustered_sum = 0.0;
  constexpr int kTrials = 400;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::vector<double> x, y, z;
    std::vector<int> cluster;
    for (int c = 0; c < 20; ++c) {
      const double centre = sim::uniform(rng, -1, 1);
      const double shared = sim::normal(rng, 1.0);
      for (int i = 0; i < 4; ++i) {
        x.push_back(sim::uniform(rng, -1, 1));
        z.push_back(centre + sim::normal(rng, 0.05));
        y.push_back(2.0 * x.back() - 1.0 + shared + sim::normal(rng, 0.5));
        cluster.push_back(c);
      }
    }
    HeldLineFit fit(x, y, z);
    const FitCovariance covariance(fit.problem, {&fit.a}, {&fit.b});
    const FitCovariance::Score score = covariance.score(fit.column, cluster);
    const double reduced_chi_square = 2 * fit.held_cost / double(x.size() - 2);
    model_sum += score.decrease / reduced_chi_square;
    ASSERT_TRUE(std::isfinite(score.clustered_statistic)) << trial;
    clustered_sum += score.clustered_statistic;
    // Without clusters there is none.
    EXPECT_TRUE(std::isnan(covariance.score(fit.column).clustered_statistic));
  }
  EXPECT_GT(model_sum / kTrials, 2.0);
  EXPECT_NEAR(clustered_sum / kTrials, 1.12, 0.25);
}

}  // namespace
}  // namespace pantilt::calib::detail
