// The rigid fit's pieces against references: the analytic Jacobians of RigidCornerResidual
// and ServoMapResidual against numeric differentiation (ceres::GradientChecker, through the lines' manifold), and
// FitCovariance's blockwise inverse against ceres::Covariance, over random rigs.
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/gradient_checker.h>
#include <ceres/line_manifold.h>
#include <gtest/gtest.h>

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

}  // namespace
}  // namespace pantilt::calib::detail
