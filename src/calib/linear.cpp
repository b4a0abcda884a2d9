// The paper's closed-form estimator (its Eq. 6 and 7), the turn angle of each frame about a
// line, and the sign convention.
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>
#include <map>

#include "internal.hpp"
#include "pantilt/core/error.hpp"

namespace pantilt::calib::detail {

Line linear_axis(const Input& input, const std::vector<int>& frames) {
  // Eq. 6: n . v + d + i d_h + j d_w = 0 for corner (i, j) = (row, col) in every frame. For a
  // fixed n the offsets c = (d, d_h, d_w) are linear: c = -(A^T A)^-1 A^T V n with rows
  // A = [1, i, j], so the residual is (I - P_A) V n and n is the eigenvector of
  // V^T (I - P_A) V with the smallest eigenvalue.
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3d> a;
  std::vector<std::pair<int, int>> index;
  for (const int k : frames) {
    for (const CornerMeasurement& c : input.frames[std::size_t(k)].corners) {
      v.push_back(c.camera_m);
      a.emplace_back(1.0, c.row, c.col);
      index.emplace_back(c.row, c.col);
    }
  }
  const Eigen::Index m = Eigen::Index(v.size());
  Eigen::MatrixXd V(m, 3);
  Eigen::MatrixXd A(m, 3);
  for (Eigen::Index r = 0; r < m; ++r) {
    V.row(r) = v[std::size_t(r)].transpose();
    A.row(r) = a[std::size_t(r)].transpose();
  }
  const Eigen::Matrix3d ata_inverse = (A.transpose() * A).inverse();
  const Eigen::MatrixXd residual_maker = V - A * (ata_inverse * (A.transpose() * V));
  const Eigen::Matrix3d scatter = V.transpose() * residual_maker;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(0.5 * (scatter + scatter.transpose()));
  const Eigen::Vector3d n = eigen.eigenvectors().col(0);
  const Eigen::Vector3d offsets = -ata_inverse * (A.transpose() * (V * n));  // d, d_h, d_w

  // Eq. 7, linearised (Kasa): |v - c_ij|^2 = r_ij^2 with c_ij = c - n s_ij, s_ij = i d_h + j d_w.
  // Expanded: 2 v.c - rho_ij = |v|^2 + 2 s_ij v.n, rho_ij = |c|^2 - 2 s_ij n.c + s_ij^2 - r_ij^2
  // absorbing the radius. v.n is constant on each corner's plane, so a shift of c along n
  // would be absorbed too: c is confined to the plane of corner (0, 0), c = -d n + x e1 + y e2.
  const Eigen::Vector3d e1 = n.unitOrthogonal();
  const Eigen::Vector3d e2 = n.cross(e1);
  const Eigen::Vector3d c0 = -offsets[0] * n;
  // Each corner's rho_ij is a free offset of its rows: eliminated by subtracting the corner's
  // mean row (Frisch-Waugh), which leaves two unknowns and costs O(rows), not a QR of a
  // rows x (2 + corners) design.
  Eigen::MatrixXd design(m, 2);
  Eigen::VectorXd rhs(m);
  std::map<std::pair<int, int>, std::pair<Eigen::Vector3d, int>> corner_sum;  // (x, y, rhs), count
  for (Eigen::Index r = 0; r < m; ++r) {
    const Eigen::Vector3d& p = v[std::size_t(r)];
    const double s = index[std::size_t(r)].first * offsets[1] + index[std::size_t(r)].second * offsets[2];
    design(r, 0) = 2 * p.dot(e1);
    design(r, 1) = 2 * p.dot(e2);
    rhs[r] = p.squaredNorm() + 2 * s * p.dot(n) - 2 * p.dot(c0);
    auto& [sum, count] = corner_sum.try_emplace(index[std::size_t(r)], Eigen::Vector3d::Zero(), 0).first->second;
    sum += Eigen::Vector3d(design(r, 0), design(r, 1), rhs[r]);
    ++count;
  }
  for (Eigen::Index r = 0; r < m; ++r) {
    const auto& [sum, count] = corner_sum.at(index[std::size_t(r)]);
    const Eigen::Vector3d mean = sum / count;
    design.row(r) -= mean.head<2>().transpose();
    rhs[r] -= mean[2];
  }
  const Eigen::Vector2d solution = design.colPivHouseholderQr().solve(rhs);
  Line line;
  line.direction = n;
  line.point = c0 + solution[0] * e1 + solution[1] * e2;
  if (!line.point.allFinite() || !line.direction.allFinite()) {
    throw Error("the closed-form axis fit failed (the frames do not turn about a line)");
  }
  return line;
}

std::vector<double> turn_angles(const Input& input, const std::vector<int>& frames, int rest, const Line& line) {
  std::map<std::pair<int, int>, Eigen::Vector3d> world;
  for (const CornerMeasurement& c : input.frames[std::size_t(rest)].corners) world[{c.row, c.col}] = c.camera_m;
  const Eigen::Vector3d& n = line.direction;
  std::vector<double> angles;
  for (const int k : frames) {
    // Sum of the in-plane cross and dot products: the angle of the summed turn, which weights
    // corners far from the axis more (their turn is measured better).
    double sine = 0.0;
    double cosine = 0.0;
    for (const CornerMeasurement& c : input.frames[std::size_t(k)].corners) {
      const auto found = world.find({c.row, c.col});
      if (found == world.end()) continue;
      Eigen::Vector3d from = found->second - line.point;
      Eigen::Vector3d to = c.camera_m - line.point;
      from -= n * n.dot(from);
      to -= n * n.dot(to);
      sine += n.dot(from.cross(to));
      cosine += from.dot(to);
    }
    angles.push_back(-std::atan2(sine, cosine));  // p_local = A(-angle) p_world
  }
  return angles;
}

bool orient(Line& line, std::vector<double>& angles, const std::vector<double>& pulses_us, double rest_us) {
  double slope = 0.0;
  for (std::size_t i = 0; i < angles.size(); ++i) slope += angles[i] * (pulses_us[i] - rest_us);
  if (!(slope < 0.0)) return false;
  line.direction = -line.direction;
  for (double& a : angles) a = -a;
  return true;
}

}  // namespace pantilt::calib::detail
