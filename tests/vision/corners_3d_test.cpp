// 3D corners (corners_3d.hpp) against truth: the depth plane fit on a synthetic depth image of
// a tilted plane, with holes and flying pixels around the corner, and PnP of a projected
// board, its corners within their covariance.
#include "pantilt/vision/corners_3d.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "pantilt/sim/random.hpp"

namespace pantilt::vision {
namespace {

PinholeCamera camera() {
  PinholeCamera c;
  c.width = 1280;
  c.height = 720;
  c.fx = c.fy = 900;
  c.cx = 639.5;
  c.cy = 359.5;
  c.distortion = {0.05, -0.02, 0.0, 0.0, 0.0};
  return c;
}

/// Depth (mm units) of the plane n.X = d seen through every pixel.
cv::Mat plane_depth(const PinholeCamera& cam, const Eigen::Vector3d& n, double d) {
  cv::Mat depth(cam.height, cam.width, CV_16UC1);
  for (int v = 0; v < cam.height; ++v) {
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector2d xy = cam.undistort_pixel(Eigen::Vector2d(u, v));
      const double z = d / n.dot(Eigen::Vector3d(xy.x(), xy.y(), 1.0));
      depth.at<std::uint16_t>(v, u) = std::uint16_t(std::lround(z * 1000));
    }
  }
  return depth;
}

TEST(CornerFromDepth, APlaneWithHolesAndFlyingPixelsGivesTheCornerWithinADepthStep) {
  const PinholeCamera cam = camera();
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.1, 1.0).normalized();
  const double d = 1.2;
  cv::Mat depth = plane_depth(cam, n, d);
  sim::Rng rng(5);
  for (int trial = 0; trial < 30; ++trial) {
    const Eigen::Vector2d pixel(sim::uniform(rng, 100, 1180), sim::uniform(rng, 100, 620));
    cv::Mat damaged = depth.clone();
    // A third of the window's pixels: holes (0) or flying pixels (half-way to a background
    // two metres behind).
    for (int i = 0; i < 60; ++i) {
      const int u = int(pixel.x()) + int(sim::uniform(rng, -7, 8));
      const int v = int(pixel.y()) + int(sim::uniform(rng, -7, 8));
      std::uint16_t& value = damaged.at<std::uint16_t>(v, u);
      value = i % 2 == 0 ? 0 : std::uint16_t(value + 1000);
    }
    DepthFitOptions options;
    options.half_window_px = 7;
    const std::optional<Eigen::Vector3d> corner = corner_from_depth(damaged, 0.001, cam, pixel, options);
    ASSERT_TRUE(corner.has_value()) << trial;
    const Eigen::Vector2d xy = cam.undistort_pixel(pixel);
    const double z = d / n.dot(Eigen::Vector3d(xy.x(), xy.y(), 1.0));
    const Eigen::Vector3d truth(xy.x() * z, xy.y() * z, z);
    // The rounding to 1 mm steps averages out over ~150 pixels: well under a step.
    EXPECT_LT((*corner - truth).norm(), 0.3e-3) << trial;
  }
}

TEST(CornerFromDepth, TooFewValidPixelsGiveNoCorner) {
  const PinholeCamera cam = camera();
  cv::Mat depth = plane_depth(cam, Eigen::Vector3d::UnitZ(), 1.0);
  depth(cv::Rect(590, 310, 100, 100)).setTo(0);
  depth.at<std::uint16_t>(360, 640) = 1000;  // a lone reading in the hole
  EXPECT_FALSE(corner_from_depth(depth, 0.001, cam, Eigen::Vector2d(640, 360)).has_value());
}

TEST(CornersFromPnp, TheBoardsCornersComeBackWithinTheirCovariance) {
  const PinholeCamera cam = camera();
  sim::Rng rng(8);
  int within = 0;
  int total = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(sim::uniform(rng, -0.4, 0.4), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(sim::uniform(rng, -0.3, 0.3), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d t(sim::uniform(rng, -0.15, 0.05), sim::uniform(rng, -0.1, 0.0), sim::uniform(rng, 0.6, 0.9));
    std::vector<Eigen::Vector3d> truth;
    std::vector<Eigen::Vector2d> pixels;
    constexpr double kSigma = 0.1;
    for (int row = 0; row < 6; ++row) {
      for (int col = 0; col < 9; ++col) {
        truth.push_back(r * Eigen::Vector3d(col * 0.025, row * 0.025, 0) + t);
        pixels.push_back(cam.project(truth.back()) + Eigen::Vector2d(sim::normal(rng, kSigma), sim::normal(rng, kSigma)));
      }
    }
    const std::optional<Corners3d> pnp = corners_from_pnp(pixels, Checkerboard{9, 6, 0.025}, cam, kSigma);
    ASSERT_TRUE(pnp.has_value());
    EXPECT_LT(pnp->rms_reprojection_px, 3 * kSigma);
    // The corners' Mahalanobis distances: chi-square with 3 degrees of freedom (up to the
    // pose's rank), so 97 % within 3 (the 14.2 of chi2(3) at 99.7 %: under sqrt 14.2 = 3.8).
    for (std::size_t i = 0; i < truth.size(); i += 10) {
      const Eigen::Vector3d e = pnp->camera_m[i] - truth[i];
      within += std::sqrt(e.dot(pnp->covariance_m2[i].ldlt().solve(e))) < 3.8;
      ++total;
    }
  }
  EXPECT_GE(within, int(0.95 * total)) << within << " of " << total;
}

}  // namespace
}  // namespace pantilt::vision
