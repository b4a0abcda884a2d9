// EXPECT_EIGEN_NEAR(a, b, tol): element-wise |a - b| <= tol, printing both matrices and their
// difference when it fails.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <sstream>

namespace pantilt::testing {

template <typename A, typename B>
::testing::AssertionResult eigen_near(const char* a_expr, const char* b_expr, const char* /*tol_expr*/,
                                      const Eigen::MatrixBase<A>& a, const Eigen::MatrixBase<B>& b,
                                      double tolerance) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    return ::testing::AssertionFailure() << a_expr << " and " << b_expr << " differ in size";
  }
  const double worst = (a - b).cwiseAbs().maxCoeff();
  if (worst <= tolerance) return ::testing::AssertionSuccess();
  const Eigen::IOFormat format(Eigen::FullPrecision, 0, ", ", "\n", "[", "]");
  return ::testing::AssertionFailure()
         << a_expr << " and " << b_expr << " differ by " << worst << " > " << tolerance << "\n"
         << a_expr << " =\n" << a.format(format) << "\n" << b_expr << " =\n" << b.format(format)
         << "\ndifference =\n" << (a - b).format(format);
}

}  // namespace pantilt::testing

#define EXPECT_EIGEN_NEAR(a, b, tol) EXPECT_PRED_FORMAT3(::pantilt::testing::eigen_near, a, b, tol)
#define ASSERT_EIGEN_NEAR(a, b, tol) ASSERT_PRED_FORMAT3(::pantilt::testing::eigen_near, a, b, tol)
