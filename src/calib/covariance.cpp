// FitCovariance: the normal matrix H = J^T J = [D B^T; B A] (D over the eliminated angles)
// inverted blockwise: S = A - B D^-1 B^T, C_kept = S^-1, C_angles = D^-1 + D^-1 B^T S^-1 B D^-1.
#include "covariance.hpp"

#include <ceres/crs_matrix.h>
#include <ceres/manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/SparseCore>
#include <cstddef>

#include "pantilt/core/detail/robust.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib::detail {

namespace {

int tangent_size(const ceres::Problem& problem, const double* block) {
  const ceres::Manifold* manifold = problem.GetManifold(block);
  return manifold != nullptr ? manifold->TangentSize() : problem.ParameterBlockSize(block);
}

}  // namespace

FitCovariance::FitCovariance(ceres::Problem& problem, const std::vector<double*>& eliminated,
                             const std::vector<double*>& kept, Rows rows)
    : problem_(problem) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = eliminated;
  options.parameter_blocks.insert(options.parameter_blocks.end(), kept.begin(), kept.end());
  options.num_threads = 2;
  options.apply_loss_function = rows == Rows::robust;
  ceres::CRSMatrix& crs = jacobian_;
  problem.Evaluate(options, nullptr, &residuals_, nullptr, &crs);
  rows_kept_.assign(residuals_.size(), true);
  if (rows == Rows::trimmed) {
    std::vector<double> sizes;
    for (const double r : residuals_) sizes.push_back(std::abs(r));
    const double scale = std::max(pantilt::detail::median(sizes) / pantilt::detail::kMedianAbsNormal, 0.1);
    for (int row = 0; row < crs.num_rows; ++row) {
      if (std::abs(residuals_[std::size_t(row)]) <= 5.0 * scale) continue;
      rows_kept_[std::size_t(row)] = false;
      residuals_[std::size_t(row)] = 0.0;
      for (int i = crs.rows[std::size_t(row)]; i < crs.rows[std::size_t(row) + 1]; ++i) crs.values[std::size_t(i)] = 0.0;
    }
  }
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
  return ambient(block, kept_covariance_.block(offset, offset, tangent, tangent));
}

Eigen::MatrixXd FitCovariance::ambient(const double* block, const Eigen::MatrixXd& tangent_covariance) const {
  const ceres::Manifold* manifold = problem_.GetManifold(block);
  if (manifold == nullptr) return tangent_covariance;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> plus(manifold->AmbientSize(),
                                                                              manifold->TangentSize());
  manifold->PlusJacobian(block, plus.data());
  return plus * tangent_covariance * plus.transpose();
}

Eigen::MatrixXd FitCovariance::kept_block_clustered(const double* block, const std::vector<int>& row_cluster) const {
  const Eigen::Index n_eliminated = d_inverse_b_.rows();
  const Eigen::Index n_kept = kept_covariance_.rows();
  const Eigen::Index offset = kept_offset_.at(block);
  const int tangent = tangent_size(problem_, block);
  // Each cluster's gradient g = J^T r, then the block's part of H^-1 g:
  // S^-1 (g_kept - (D^-1 B^T)^T g_eliminated).
  std::map<int, std::vector<int>> rows_of;
  for (int row = 0; row < jacobian_.num_rows; ++row) {
    const int cluster = row_cluster.at(std::size_t(row));
    rows_of[cluster < 0 ? -1 - row : cluster].push_back(row);
  }
  Eigen::MatrixXd meat = Eigen::MatrixXd::Zero(tangent, tangent);
  Eigen::VectorXd g_eliminated(n_eliminated);
  Eigen::VectorXd g_kept(n_kept);
  const Eigen::Index first_column = n_eliminated + offset;
  int informative = 0;  // clusters whose rows depend on the block
  for (const auto& [cluster, rows] : rows_of) {
    g_eliminated.setZero();
    g_kept.setZero();
    bool depends = false;
    for (const int row : rows) {
      const double r = residuals_[std::size_t(row)];
      for (int i = jacobian_.rows[std::size_t(row)]; i < jacobian_.rows[std::size_t(row) + 1]; ++i) {
        const int col = jacobian_.cols[std::size_t(i)];
        depends = depends || (col >= first_column && col < first_column + tangent && jacobian_.values[std::size_t(i)] != 0);
        const double v = jacobian_.values[std::size_t(i)] * r;
        if (col < n_eliminated) {
          g_eliminated[col] += v;
        } else {
          g_kept[col - n_eliminated] += v;
        }
      }
    }
    const Eigen::VectorXd x =
        kept_covariance_.middleRows(offset, tangent) * (g_kept - d_inverse_b_.transpose() * g_eliminated);
    meat += x * x.transpose();
    informative += depends;
  }
  // The finite-sample correction G / (G - p) for G informative clusters and p = the block's
  // degrees of freedom (a line is seen by a dozen frames of its sweep, not hundreds).
  if (informative <= tangent + 1) {
    throw Error("the calibration's covariance: too few frames see this axis for a frame-clustered covariance");
  }
  return ambient(block, meat * (double(informative) / double(informative - tangent)));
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

Eigen::VectorXd FitCovariance::row_leverages() const {
  const Eigen::Index n_eliminated = d_inverse_b_.rows();
  // C = [D^-1 + M (D^-1 B^T)^T, -M; -M^T, S^-1] with M = D^-1 B^T S^-1; a row touches at most
  // a few eliminated blocks, so only D^-1's entries between those are needed.
  const Eigen::MatrixXd m = d_inverse_b_ * kept_covariance_;
  Eigen::MatrixXd d_inverse = eliminated_normal_.solve(Eigen::MatrixXd::Identity(n_eliminated, n_eliminated));
  Eigen::VectorXd leverages(jacobian_.num_rows);
  for (int row = 0; row < jacobian_.num_rows; ++row) {
    double h = 0.0;
    const int begin = jacobian_.rows[std::size_t(row)];
    const int end = jacobian_.rows[std::size_t(row) + 1];
    for (int i = begin; i < end; ++i) {
      const int ci = jacobian_.cols[std::size_t(i)];
      const double vi = jacobian_.values[std::size_t(i)];
      if (vi == 0.0) continue;
      for (int j = begin; j < end; ++j) {
        const int cj = jacobian_.cols[std::size_t(j)];
        const double vj = jacobian_.values[std::size_t(j)];
        double c = 0.0;
        if (ci < n_eliminated && cj < n_eliminated) {
          c = d_inverse(ci, cj) + m.row(ci).dot(d_inverse_b_.row(cj));
        } else if (ci < n_eliminated) {
          c = -m(ci, cj - n_eliminated);
        } else if (cj < n_eliminated) {
          c = -m(cj, ci - n_eliminated);
        } else {
          c = kept_covariance_(ci - n_eliminated, cj - n_eliminated);
        }
        h += vi * c * vj;
      }
    }
    leverages[row] = h;
  }
  return leverages;
}

FitCovariance::Score FitCovariance::score(const Eigen::MatrixXd& columns, const std::vector<int>& row_cluster) const {
  const Eigen::Index n_eliminated = d_inverse_b_.rows();
  const Eigen::Index n_kept = kept_covariance_.rows();
  const Eigen::Index k = columns.cols();
  // J^T C and the free blocks' gradient J^T r (zero at the fit's own optimum; not quite, when
  // the rows are trimmed instead of weighed by the robust loss), by each row's free columns.
  Eigen::MatrixXd c_eliminated = Eigen::MatrixXd::Zero(n_eliminated, k);
  Eigen::MatrixXd c_kept = Eigen::MatrixXd::Zero(n_kept, k);
  Eigen::VectorXd g_eliminated = Eigen::VectorXd::Zero(n_eliminated);
  Eigen::VectorXd g_kept = Eigen::VectorXd::Zero(n_kept);
  for (int row = 0; row < jacobian_.num_rows; ++row) {
    const double r = residuals_[std::size_t(row)];
    for (int i = jacobian_.rows[std::size_t(row)]; i < jacobian_.rows[std::size_t(row) + 1]; ++i) {
      const int col = jacobian_.cols[std::size_t(i)];
      const double v = jacobian_.values[std::size_t(i)];
      if (col < n_eliminated) {
        c_eliminated.row(col) += v * columns.row(row);
        g_eliminated[col] += v * r;
      } else {
        c_kept.row(col - n_eliminated) += v * columns.row(row);
        g_kept[col - n_eliminated] += v * r;
      }
    }
  }
  // H^-1 J^T C blockwise: x_kept = S^-1 (c_kept - (D^-1 B^T)^T c_eliminated), x_eliminated =
  // D^-1 c_eliminated - D^-1 B^T x_kept.
  const Eigen::MatrixXd x_kept = kept_covariance_ * (c_kept - d_inverse_b_.transpose() * c_eliminated);
  const Eigen::MatrixXd x_eliminated = eliminated_normal_.solve(c_eliminated) - d_inverse_b_ * x_kept;
  const Eigen::MatrixXd information =
      columns.transpose() * columns - c_eliminated.transpose() * x_eliminated - c_kept.transpose() * x_kept;
  // The held gradient, less what the free parameters' own step would take of it: the decrease
  // freeing the quantity adds to the free parameters' Gauss-Newton step.
  const Eigen::VectorXd gradient =
      columns.transpose() * Eigen::Map<const Eigen::VectorXd>(residuals_.data(), Eigen::Index(residuals_.size())) -
      x_eliminated.transpose() * g_eliminated - x_kept.transpose() * g_kept;
  Score score;
  score.step_covariance = information.ldlt().solve(Eigen::MatrixXd::Identity(k, k));
  score.step = -score.step_covariance * gradient;
  score.decrease = gradient.dot(score.step_covariance * gradient);
  if (row_cluster.empty()) return score;
  if (row_cluster.size() != std::size_t(jacobian_.num_rows)) {
    throw Error("the score test's clusters: one for each of the problem's residual rows");
  }
  // Each cluster's term of g: sum over its rows of (c_row - j_row H^-1 J^T C) r_row, whose sum
  // over the clusters is g.
  std::map<int, Eigen::VectorXd> terms;
  for (int row = 0; row < jacobian_.num_rows; ++row) {
    const double r = residuals_[std::size_t(row)];
    if (r == 0.0) continue;
    Eigen::VectorXd projected = columns.row(row).transpose();
    for (int i = jacobian_.rows[std::size_t(row)]; i < jacobian_.rows[std::size_t(row) + 1]; ++i) {
      const int col = jacobian_.cols[std::size_t(i)];
      const double v = jacobian_.values[std::size_t(i)];
      projected -= v * (col < n_eliminated ? x_eliminated.row(col) : x_kept.row(col - n_eliminated)).transpose();
    }
    const int cluster = row_cluster[std::size_t(row)];
    auto [at, added] = terms.try_emplace(cluster < 0 ? -1 - row : cluster, Eigen::VectorXd::Zero(k));
    at->second += projected * r;
  }
  const Eigen::Index clusters = Eigen::Index(terms.size());
  if (clusters <= k + 1) return score;
  const Eigen::VectorXd mean = gradient / double(clusters);
  Eigen::MatrixXd spread = Eigen::MatrixXd::Zero(k, k);
  for (const auto& [cluster, term] : terms) spread += (term - mean) * (term - mean).transpose();
  spread *= double(clusters) / double(clusters - 1);
  const Eigen::LDLT<Eigen::MatrixXd> v(spread);
  if (v.info() != Eigen::Success || !(v.vectorD().minCoeff() > 0.0)) return score;
  score.clustered_statistic = gradient.dot(v.solve(gradient));
  return score;
}

AngleCovariance FitCovariance::angle_covariance() const {
  return {eliminated_variances(), [this](const Eigen::MatrixXd& a) { return eliminated_quadratic(a); }};
}

namespace {

/// The canonical point p = o - (o.n) n of a line (o, n) and its covariance from the line's
/// 6 x 6 covariance: J = [I - n n^T, -(n o^T + (o.n) I)].
Eigen::Matrix3d point_covariance(const double* line, const Eigen::Matrix<double, 6, 6>& covariance) {
  const Eigen::Map<const Eigen::Vector3d> o(line);
  const Eigen::Map<const Eigen::Vector3d> n(line + 3);
  Eigen::Matrix<double, 3, 6> j;
  j.leftCols<3>() = Eigen::Matrix3d::Identity() - n * n.transpose();
  j.rightCols<3>() = -(n * o.transpose() + n.dot(o) * Eigen::Matrix3d::Identity());
  return j * covariance * j.transpose();
}

}  // namespace

void line_uncertainty(const detail::FitCovariance& covariance, const double* line, double variance_factor,
                      bool frame_correlated, const std::vector<int>& row_frame, JointUncertainty& uncertainty) {
  const Eigen::Matrix<double, 6, 6> scaled = frame_correlated ? covariance.kept_block_clustered(line, row_frame)
                                                              : covariance.kept_block(line) * variance_factor;
  uncertainty.direction_deg = rad_to_deg(std::sqrt(scaled.bottomRightCorner<3, 3>().trace()));
  uncertainty.point_mm = std::sqrt(point_covariance(line, scaled).trace()) * 1e3;
}

}  // namespace pantilt::calib::detail
