// corner_from_depth() and corners_from_pnp() (corners_3d.hpp).
#include "pantilt/vision/corners_3d.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>

#include "pantilt/core/detail/robust.hpp"

namespace pantilt::vision {

namespace {

struct PlaneSample {
  Eigen::Vector2d xy;    ///< undistorted normalised coordinates of the pixel centre
  double inverse_z = 0;  ///< 1 / depth (1/m)
};

/// Least squares of 1/z = a + b x + c y over the kept samples.
std::optional<Eigen::Vector3d> fit_plane(const std::vector<PlaneSample>& samples, const std::vector<bool>& keep) {
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!keep[i]) continue;
    const Eigen::Vector3d row(1.0, samples[i].xy.x(), samples[i].xy.y());
    normal += row * row.transpose();
    rhs += row * samples[i].inverse_z;
    ++count;
  }
  if (count < 3) return std::nullopt;
  const Eigen::LDLT<Eigen::Matrix3d> solver(normal);
  if (solver.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d plane = solver.solve(rhs);
  if (!plane.allFinite()) return std::nullopt;
  return plane;
}

}  // namespace

std::optional<Eigen::Vector3d> corner_from_depth(const cv::Mat& depth, double depth_scale_m,
                                                 const PinholeCamera& camera, const Eigen::Vector2d& pixel,
                                                 const DepthFitOptions& options) {
  const int h = options.half_window_px;
  const int u0 = int(std::lround(pixel.x()));
  const int v0 = int(std::lround(pixel.y()));
  std::vector<PlaneSample> samples;
  for (int v = std::max(0, v0 - h); v <= std::min(depth.rows - 1, v0 + h); ++v) {
    const std::uint16_t* row = depth.ptr<std::uint16_t>(v);
    for (int u = std::max(0, u0 - h); u <= std::min(depth.cols - 1, u0 + h); ++u) {
      if (row[u] == 0) continue;
      samples.push_back({camera.undistort_pixel(Eigen::Vector2d(u, v)), 1.0 / (row[u] * depth_scale_m)});
    }
  }
  const double window = double((2 * h + 1) * (2 * h + 1));
  if (double(samples.size()) < options.min_valid_fraction * window) return std::nullopt;
  std::vector<bool> keep(samples.size(), true);
  std::optional<Eigen::Vector3d> plane = fit_plane(samples, keep);
  // Twice: drop the samples beyond 3 robust sigmas (flying pixels, the background seen through
  // a hole) and refit. The floor of the scale: one depth step at this range.
  for (int round = 0; round < 2 && plane; ++round) {
    std::vector<double> residuals;
    for (const PlaneSample& s : samples) {
      residuals.push_back(std::abs(s.inverse_z - ((*plane)[0] + (*plane)[1] * s.xy.x() + (*plane)[2] * s.xy.y())));
    }
    std::vector<double> sorted = residuals;
    const double z = 1.0 / (*plane)[0];
    const double floor = depth_scale_m / (z * z);
    const double scale = std::max(pantilt::detail::median(sorted) / pantilt::detail::kMedianAbsNormal, floor);
    int kept = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) kept += (keep[i] = residuals[i] <= 3 * scale);
    if (double(kept) < options.min_valid_fraction * window) return std::nullopt;
    plane = fit_plane(samples, keep);
  }
  if (!plane) return std::nullopt;
  const Eigen::Vector2d xy = camera.undistort_pixel(pixel);
  const double inverse_z = (*plane)[0] + (*plane)[1] * xy.x() + (*plane)[2] * xy.y();
  if (!(inverse_z > 0)) return std::nullopt;
  const double z = 1.0 / inverse_z;
  return Eigen::Vector3d(xy.x() * z, xy.y() * z, z);
}

std::optional<Corners3d> corners_from_pnp(const std::vector<Eigen::Vector2d>& pixels, const Checkerboard& board,
                                          const PinholeCamera& camera, double pixel_sigma_px) {
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      const Eigen::Vector3d x = board.corner_m(r, c);
      object.emplace_back(x.x(), x.y(), x.z());
      const Eigen::Vector2d& p = pixels[std::size_t(board.index(r, c))];
      image.emplace_back(p.x(), p.y());
    }
  }
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::vector<double> distortion(camera.distortion.begin(), camera.distortion.end());
  cv::Mat rvec;
  cv::Mat tvec;
  if (!cv::solvePnP(object, image, k, distortion, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) return std::nullopt;
  // The reprojection Jacobian with respect to (rvec, tvec): 2N x 6 from projectPoints.
  std::vector<cv::Point2d> projected;
  cv::Mat jacobian;
  cv::projectPoints(object, rvec, tvec, k, distortion, projected, jacobian);
  Eigen::MatrixXd j(jacobian.rows, 6);
  for (int r = 0; r < jacobian.rows; ++r) {
    for (int c = 0; c < 6; ++c) j(r, c) = jacobian.at<double>(r, c);
  }
  const Eigen::Matrix<double, 6, 6> pose_covariance =
      pixel_sigma_px * pixel_sigma_px * (j.transpose() * j).inverse();
  Corners3d result;
  double squares = 0.0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    squares += std::pow(projected[i].x - image[i].x, 2) + std::pow(projected[i].y - image[i].y, 2);
  }
  result.rms_reprojection_px = std::sqrt(squares / double(image.size()));
  // Each corner's position and its derivative with respect to the pose, by central differences
  // of R(rvec) X + t (the rotation's derivative in the Rodrigues vector is not simple).
  const auto corner_at = [&](const cv::Vec3d& r, const cv::Vec3d& t, const cv::Point3d& x) {
    cv::Matx33d rotation;
    cv::Rodrigues(r, rotation);
    const cv::Vec3d q = rotation * cv::Vec3d(x.x, x.y, x.z) + t;
    return Eigen::Vector3d(q[0], q[1], q[2]);
  };
  const cv::Vec3d r0(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  const cv::Vec3d t0(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
  for (const cv::Point3d& x : object) {
    Eigen::Matrix<double, 3, 6> d;
    for (int p = 0; p < 6; ++p) {
      constexpr double kStep = 1e-6;
      cv::Vec3d r_plus = r0, r_minus = r0, t_plus = t0, t_minus = t0;
      if (p < 3) {
        r_plus[p] += kStep;
        r_minus[p] -= kStep;
      } else {
        t_plus[p - 3] += kStep;
        t_minus[p - 3] -= kStep;
      }
      d.col(p) = (corner_at(r_plus, t_plus, x) - corner_at(r_minus, t_minus, x)) / (2 * kStep);
    }
    result.camera_m.push_back(corner_at(r0, t0, x));
    result.covariance_m2.push_back(d * pose_covariance * d.transpose());
  }
  return result;
}

}  // namespace pantilt::vision
