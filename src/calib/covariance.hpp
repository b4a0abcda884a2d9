// The covariance of the rigid fit at its solution (not installed): C = (J^T J)^-1 from the
// Jacobian in the parameters' tangent spaces (robust loss applied), the angle blocks
// eliminated first. Their block of J^T J is sparse (a frame couples at most one pan and one
// tilt move), the kept blocks (corners, lines) few, so the cost grows linearly with the
// number of frames; ceres::Covariance (sparse QR of all of J, then every requested pair of
// angles) grew faster and was most of the calibration's time.
#pragma once

#include <ceres/problem.h>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <map>
#include <vector>

namespace pantilt::calib::detail {

class FitCovariance {
 public:
  /// `eliminated`: free scalar blocks (the angles); `kept`: the other free blocks. Together
  /// they must be every free block of `problem`. Throws Error when J^T J is singular.
  FitCovariance(ceres::Problem& problem, const std::vector<double*>& eliminated, const std::vector<double*>& kept);

  /// The covariance of a kept block in its ambient coordinates (through its manifold).
  Eigen::MatrixXd kept_block(const double* block) const;

  /// a^T C a, C the covariance of the eliminated blocks; a has one row per eliminated block,
  /// in their order.
  Eigen::MatrixXd eliminated_quadratic(const Eigen::MatrixXd& a) const;

  /// The variances of the eliminated blocks.
  Eigen::VectorXd eliminated_variances() const;

 private:
  ceres::Problem& problem_;
  std::map<const double*, Eigen::Index> kept_offset_;  ///< tangent column among the kept
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> eliminated_normal_;  ///< D
  Eigen::MatrixXd d_inverse_b_;  ///< D^-1 B^T (eliminated x kept)
  Eigen::MatrixXd kept_covariance_;  ///< (A - B D^-1 B^T)^-1, tangent
};

}  // namespace pantilt::calib::detail
