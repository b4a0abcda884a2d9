// The covariance of the rigid fit at its solution (not installed): C = (J^T J)^-1 from the
// Jacobian in the parameters' tangent spaces (robust loss applied), the angle blocks
// eliminated first. Their block of J^T J is sparse (a frame couples at most one pan and one
// tilt move), the kept blocks (corners, lines) few, so the cost grows linearly with the
// number of frames; ceres::Covariance (sparse QR of all of J, then every requested pair of
// angles) grew faster and was most of the calibration's time.
#pragma once

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>

#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <limits>
#include <map>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "servo_map_fit.hpp"

namespace pantilt::calib::detail {

class FitCovariance {
 public:
  /// How the rows enter: as the fit's robust loss weighs them (the sigmas' covariance), or
  /// without it and with the rows beyond 5 robust sigmas of all rows left out (trimmed: a score
  /// test's own consistent linearisation, since the loss' correction of the Jacobian is not the
  /// derivative of its weighted residuals).
  enum class Rows { robust, trimmed };

  /// `eliminated`: free scalar blocks (the angles); `kept`: the other free blocks. Together
  /// they must be every free block of `problem`. Throws Error when J^T J is singular.
  FitCovariance(ceres::Problem& problem, const std::vector<double*>& eliminated, const std::vector<double*>& kept,
                Rows rows = Rows::robust);

  /// Trimmed: whether each row is kept (the others are zero in the Jacobian and residuals).
  const std::vector<bool>& rows_kept() const { return rows_kept_; }

  /// The covariance of a kept block in its ambient coordinates (through its manifold).
  Eigen::MatrixXd kept_block(const double* block) const;

  /// a^T C a, C the covariance of the eliminated blocks; a has one row per eliminated block,
  /// in their order.
  Eigen::MatrixXd eliminated_quadratic(const Eigen::MatrixXd& a) const;

  /// The variances of the eliminated blocks.
  Eigen::VectorXd eliminated_variances() const;

  /// The residuals at the solution (whitened, the robust loss applied), in the problem's order.
  const std::vector<double>& residuals() const { return residuals_; }

  /// What freeing a held quantity would do, by Rao's score test at the solution: `columns` are
  /// its parameters' columns of the residuals' Jacobian (the rows in the problem's order, the
  /// derivatives of residuals() by each parameter). With g = C^T r - C^T J H^-1 J^T r (the held
  /// gradient less what the free blocks' own step takes of it; J^T r is zero at the fit's
  /// optimum) and the information left once the free parameters have taken up what they can,
  /// S = C^T C - C^T J H^-1 J^T C (H = J^T J over the free blocks), the residuals' sum of squares
  /// would fall by about g^T S^-1 g more than by the free step alone (a chi-square of the
  /// columns' count when the held values are right and the residuals have unit variance), by
  /// the Gauss-Newton step -S^-1 g, whose covariance is S^-1.
  ///
  /// With `row_cluster` (each row's cluster, the frame it was seen in; -1: a cluster of its
  /// own), also the cluster-robust statistic g^T V^-1 g, V = G / (G - 1) sum_c (g_c - g / G)
  /// (g_c - g / G)^T over the G clusters' terms g_c of g (Hotelling's T^2 of their mean): a
  /// chi-square of the columns' count when the held values are right whatever the residuals'
  /// variance and their correlation within a frame, where g^T S^-1 g over the reduced
  /// chi-square assumes the noise model whitens them exactly (a learned pixel sigma that also
  /// took up errors shared by a frame's corners makes it half its mean for the focal length).
  /// Centred, so that a held value off, which moves every frame's term the same way, makes V
  /// small rather than large. NaN without clusters or with no more clusters than columns + 1.
  struct Score {
    double decrease = 0.0;
    Eigen::VectorXd step;
    Eigen::MatrixXd step_covariance;
    double clustered_statistic = std::numeric_limits<double>::quiet_NaN();
  };
  Score score(const Eigen::MatrixXd& columns, const std::vector<int>& row_cluster = {}) const;

  /// The eliminated blocks' covariance as the servo-map fit takes it (their variances and the
  /// quadratic form), valid while this object lives.
  AngleCovariance angle_covariance() const;

  /// Each residual row's leverage h = j C j^T (j its row of the Jacobian, C the covariance of
  /// every block): the share of it the fit takes up, so that 1 - h is the row's part of the
  /// degrees of freedom (they sum to the residuals less the parameters).
  Eigen::VectorXd row_leverages() const;

  /// The cluster-robust ("sandwich") covariance of a kept block, ambient: H^-1 (sum_c g_c
  /// g_c^T) H^-1 with g_c = J_c^T r_c over the residual rows of cluster c (row_cluster[row];
  /// -1: the row is a cluster of its own). Right whatever the correlation of the errors
  /// within a cluster (e.g. the corners of one PnP frame, which share its pose error),
  /// where the model-based (J^T J)^-1 assumes none; times G / (G - p) for the G clusters
  /// that depend on the block and its p degrees of freedom. Not to be scaled by the
  /// residuals. Throws Error when G <= p + 1.
  Eigen::MatrixXd kept_block_clustered(const double* block, const std::vector<int>& row_cluster) const;

 private:
  Eigen::MatrixXd ambient(const double* block, const Eigen::MatrixXd& tangent_covariance) const;

  ceres::Problem& problem_;
  ceres::CRSMatrix jacobian_;
  std::vector<double> residuals_;
  std::vector<bool> rows_kept_;
  std::map<const double*, Eigen::Index> kept_offset_;  ///< tangent column among the kept
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> eliminated_normal_;  ///< D
  Eigen::MatrixXd d_inverse_b_;  ///< D^-1 B^T (eliminated x kept)
  Eigen::MatrixXd kept_covariance_;  ///< (A - B D^-1 B^T)^-1, tangent
};

/// A line's direction (deg) and canonical point (mm) 1-sigma, from the fit's covariance of its
/// block (origin, direction). Corners with their own covariances (PnP) share each frame's pose
/// error, which those covariances leave out: their lines take the frame-clustered sandwich
/// covariance (`row_frame`: each residual row's frame), which needs no model of that
/// correlation; otherwise the model-based covariance scaled by the reduced chi-square.
void line_uncertainty(const FitCovariance& covariance, const double* line, double variance_factor, bool frame_correlated,
                      const std::vector<int>& row_frame, JointUncertainty& uncertainty);

}  // namespace pantilt::calib::detail
