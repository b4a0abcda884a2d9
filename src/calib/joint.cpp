// The `joint` estimator: the paper's plane-and-circle model of one sweep fitted by Ceres with
// geometric residuals, from the closed form.
#include <ceres/ceres.h>
#include <ceres/line_manifold.h>

#include <map>

#include "cost_functions.hpp"
#include "fit_problem.hpp"
#include "internal.hpp"

namespace pantilt::calib::detail {

Line joint_axis(const Input& input, const std::vector<int>& frames, const Line& start, const Options& options) {
  double line[6];
  Eigen::Vector3d::Map(line) = start.point;
  Eigen::Vector3d::Map(line + 3) = start.direction.normalized();
  const Eigen::Vector3d& n = start.direction;
  // Start the offsets and radii from the closed form's line.
  std::map<std::pair<int, int>, std::pair<double, int>> radius_sum;  // per corner: sum, count
  double offsets[3] = {0.0, 0.0, 0.0};
  {
    // d, d_h, d_w by least squares on n.v + d + i d_h + j d_w = 0.
    Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
    Eigen::Vector3d atb = Eigen::Vector3d::Zero();
    for (const int k : frames) {
      for (const CornerMeasurement& c : input.frames[std::size_t(k)].corners) {
        const Eigen::Vector3d a(1.0, c.row, c.col);
        ata += a * a.transpose();
        atb -= a * n.dot(c.camera_m);
        Eigen::Vector3d radial = c.camera_m - start.point;
        radial -= n * n.dot(radial);
        auto& [sum, count] = radius_sum[{c.row, c.col}];
        sum += radial.norm();
        ++count;
      }
    }
    Eigen::Vector3d::Map(offsets) = ata.ldlt().solve(atb);
  }
  std::map<std::pair<int, int>, double> radii;
  for (const auto& [corner, sum_count] : radius_sum) radii[corner] = sum_count.first / sum_count.second;

  // Residuals are in metres; the loss scale is robust_scale_sigma times a nominal 1 mm.
  FitProblem fit(options.robust_scale_sigma * 1e-3);
  for (const int k : frames) {
    for (const CornerMeasurement& c : input.frames[std::size_t(k)].corners) {
      fit.problem().AddResidualBlock(CircleResidual::Create(c.camera_m, c.row, c.col), fit.loss(), line, offsets,
                                     &radii[{c.row, c.col}]);
    }
  }
  fit.problem().SetManifold(line, new ceres::LineManifold<3>);
  solve(fit.problem(), SolveSettings::per_sweep(options), "joint axis fit");
  Line result;
  result.point = Eigen::Map<const Eigen::Vector3d>(line);
  result.direction = Eigen::Map<const Eigen::Vector3d>(line + 3).normalized();
  return result;
}

}  // namespace pantilt::calib::detail
