// FitCovariance: the normal matrix H = J^T J = [D B^T; B A] (D over the eliminated angles)
// inverted blockwise: S = A - B D^-1 B^T, C_kept = S^-1, C_angles = D^-1 + D^-1 B^T S^-1 B D^-1.
#include "covariance.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <cstddef>

#include "pantilt/core/error.hpp"

namespace pantilt::calib::detail {

namespace {

int tangent_size(const ceres::Problem& problem, const double* block) {
  const ceres::Manifold* manifold = problem.GetManifold(block);
  return manifold != nullptr ? manifold->TangentSize() : problem.ParameterBlockSize(block);
}

}  // namespace

FitCovariance::FitCovariance(ceres::Problem& problem, const std::vector<double*>& eliminated,
                             const std::vector<double*>& kept)
    : problem_(problem) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = eliminated;
  options.parameter_blocks.insert(options.parameter_blocks.end(), kept.begin(), kept.end());
  options.num_threads = 2;
  ceres::CRSMatrix crs;
  problem.Evaluate(options, nullptr, nullptr, nullptr, &crs);
  const Eigen::Index n_eliminated = Eigen::Index(eliminated.size());
  Eigen::Index n_kept = 0;
  for (const double* block : kept) {
    kept_offset_[block] = n_kept;
    n_kept += tangent_size(problem, block);
  }
  // J^T J accumulated row by row into its three parts (a row has a dozen non-zeros): the
  // eliminated part D sparse, B^T and A dense.
  std::vector<Eigen::Triplet<double>> d_entries;
  Eigen::MatrixXd b_transpose = Eigen::MatrixXd::Zero(n_eliminated, n_kept);
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(n_kept, n_kept);
  for (int row = 0; row < crs.num_rows; ++row) {
    for (int i = crs.rows[std::size_t(row)]; i < crs.rows[std::size_t(row) + 1]; ++i) {
      const int ci = crs.cols[std::size_t(i)];
      const double vi = crs.values[std::size_t(i)];
      for (int j = crs.rows[std::size_t(row)]; j < crs.rows[std::size_t(row) + 1]; ++j) {
        const int cj = crs.cols[std::size_t(j)];
        const double product = vi * crs.values[std::size_t(j)];
        if (ci < n_eliminated && cj < n_eliminated) {
          d_entries.emplace_back(ci, cj, product);
        } else if (ci < n_eliminated) {
          b_transpose(ci, cj - n_eliminated) += product;
        } else if (cj >= n_eliminated) {
          a(ci - n_eliminated, cj - n_eliminated) += product;
        }
      }
    }
  }
  Eigen::SparseMatrix<double> d(n_eliminated, n_eliminated);
  d.setFromTriplets(d_entries.begin(), d_entries.end());
  eliminated_normal_.compute(d);
  if (eliminated_normal_.info() != Eigen::Success) throw Error("the calibration's covariance: an angle is not determined");
  d_inverse_b_ = eliminated_normal_.solve(b_transpose);
  const Eigen::MatrixXd schur = a - b_transpose.transpose() * d_inverse_b_;
  const Eigen::LLT<Eigen::MatrixXd> schur_factor(schur);
  if (schur_factor.info() != Eigen::Success) {
    throw Error("the calibration's covariance: the axes and corners are not determined (singular information)");
  }
  kept_covariance_ = schur_factor.solve(Eigen::MatrixXd::Identity(n_kept, n_kept));
}

Eigen::MatrixXd FitCovariance::kept_block(const double* block) const {
  const Eigen::Index offset = kept_offset_.at(block);
  const int tangent = tangent_size(problem_, block);
  const Eigen::MatrixXd c = kept_covariance_.block(offset, offset, tangent, tangent);
  const ceres::Manifold* manifold = problem_.GetManifold(block);
  if (manifold == nullptr) return c;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(manifold->AmbientSize(), tangent);
  manifold->PlusJacobian(block, plus.data());
  return plus * c * plus.transpose();
}

Eigen::MatrixXd FitCovariance::eliminated_quadratic(const Eigen::MatrixXd& a) const {
  const Eigen::MatrixXd through_kept = d_inverse_b_.transpose() * a;
  return a.transpose() * eliminated_normal_.solve(a) + through_kept.transpose() * kept_covariance_ * through_kept;
}

Eigen::VectorXd FitCovariance::eliminated_variances() const {
  const Eigen::Index n = d_inverse_b_.rows();
  Eigen::VectorXd variances = (d_inverse_b_ * kept_covariance_).cwiseProduct(d_inverse_b_).rowwise().sum();
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    unit[i] = 1.0;
    variances[i] += eliminated_normal_.solve(unit)[i];
    unit[i] = 0.0;
  }
  return variances;
}

}  // namespace pantilt::calib::detail
