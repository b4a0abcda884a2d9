// PinholeCamera: OpenCV's distortion model by hand, project/unproject round trips, rays.
#include "pantilt/core/pinhole_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <random>
#include <string>

#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/scenario.hpp"
#include "support/eigen_near.hpp"

namespace pantilt {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

TEST(PinholeCamera, MatchesOpenCvFormulaByHand) {
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 500;
  camera.fy = 510;
  camera.cx = 320;
  camera.cy = 240;
  camera.distortion = {0.1, 0.01, 0.001, 0.002, 0.0001};
  // x' = 0.1, y' = 0.2, r^2 = 0.05: radial = 1 + 0.1*0.05 + 0.01*0.0025 + 0.0001*0.000125
  const double radial = 1.0000250125 + 0.005;
  const double xd = 0.1 * radial + 2 * 0.001 * 0.1 * 0.2 + 0.002 * (0.05 + 2 * 0.01);
  const double yd = 0.2 * radial + 0.001 * (0.05 + 2 * 0.04) + 2 * 0.002 * 0.1 * 0.2;
  EXPECT_EIGEN_NEAR(camera.project(Vector3d(0.2, 0.4, 2.0)), Vector2d(500 * xd + 320, 510 * yd + 240), 1e-12);
}

TEST(PinholeCamera, UnprojectInvertsProjectOnRandomCameras) {
  std::mt19937_64 rng(6);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const PinholeCamera camera = sim::random_model(seed).camera;
    for (int trial = 0; trial < 200; ++trial) {
      const Vector2d pixel(sim::uniform(rng, 0, camera.width - 1), sim::uniform(rng, 0, camera.height - 1));
      const double z = sim::uniform(rng, 0.3, 8.0);
      const Vector3d point = camera.unproject(pixel, z);
      EXPECT_NEAR(point.z(), z, 1e-15);
      EXPECT_EIGEN_NEAR(camera.project(point), pixel, 1e-9);
      const Vector3d ray = camera.ray(pixel);
      EXPECT_NEAR(ray.norm(), 1.0, 1e-15);
      EXPECT_EIGEN_NEAR(camera.project(3.0 * ray), pixel, 1e-9);
    }
  }
}

// The one check of a camera: every random rig's lens and the strong webcam lenses pass (and
// every pixel of theirs has a ray); lenses that fold inside the image, scale by more than 3,
// or numbers no camera has are refused, naming the field.
TEST(PinholeCamera, ProblemAcceptsRealLensesAndNamesWhatNoLensDoes) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const PinholeCamera camera = sim::random_model(seed).camera;
    EXPECT_FALSE(camera.problem()) << seed << ": " << camera.invariant_violation();
    EXPECT_TRUE(camera.try_ray(Vector2d(0, 0)));
    EXPECT_TRUE(camera.try_ray(Vector2d(camera.width - 1, camera.height - 1)));
  }
  for (std::uint64_t seed = 0; seed < 50; ++seed) {  // the random webcams' strong lenses
    const PinholeCamera camera = sim::random_webcam_scenario(seed).truth.camera;
    EXPECT_FALSE(camera.problem()) << seed << ": " << camera.invariant_violation();
    EXPECT_TRUE(camera.try_ray(Vector2d(camera.width - 1, camera.height - 1)));
  }
  PinholeCamera wide;  // about 90 deg across, barrel distortion as strong as webcams have
  wide.width = 1280;
  wide.height = 720;
  wide.fx = wide.fy = 640;
  wide.cx = 639.5;
  wide.cy = 359.5;
  wide.distortion = {-0.27, 0.085, 0.0009, -0.0006, 0.0};
  EXPECT_FALSE(wide.problem()) << wide.invariant_violation();
  const auto field = [&](auto change) {
    PinholeCamera camera = wide;
    change(camera);
    const std::optional<PinholeCamera::Problem> problem = camera.problem();
    return problem ? problem->field : std::string("none");
  };
  EXPECT_EQ(field([](PinholeCamera& c) { c.distortion[0] = -1.0; }), "distortion");  // folds at r = 0.577
  EXPECT_EQ(field([](PinholeCamera& c) { c.distortion[0] = 50.0; }), "distortion");  // scales by 4
  EXPECT_EQ(field([](PinholeCamera& c) { c.distortion[1] = 1e300; }), "distortion");
  EXPECT_EQ(field([](PinholeCamera& c) { c.fx = 1e300; }), "fx");
  EXPECT_EQ(field([](PinholeCamera& c) { c.fy = 0; }), "fy");
  EXPECT_EQ(field([](PinholeCamera& c) { c.cx = -5000; }), "cx");
  EXPECT_EQ(field([](PinholeCamera& c) { c.cy = NAN; }), "cy");
  EXPECT_EQ(field([](PinholeCamera& c) { c.width = 0; }), "width");
}

TEST(PinholeCamera, PrincipalPointRayIsTheOpticalAxis) {
  const PinholeCamera camera = sim::random_model(7).camera;
  EXPECT_EIGEN_NEAR(camera.ray(camera.principal_point()), Vector3d::UnitZ(), 1e-15);
}

TEST(PinholeCamera, DistortionJacobianEqualsNumeric) {
  std::mt19937_64 rng(8);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const PinholeCamera camera = sim::random_model(seed).camera;
    const Vector2d x(sim::uniform(rng, -0.6, 0.6), sim::uniform(rng, -0.4, 0.4));
    Eigen::Matrix2d numeric;
    const double h = 1e-7;
    for (int i = 0; i < 2; ++i) {
      const Vector2d step = Vector2d::Unit(i) * h;
      numeric.col(i) = (camera.distort(x + step) - camera.distort(x - step)) / (2 * h);
    }
    EXPECT_EIGEN_NEAR(camera.distortion_jacobian(x), numeric, 1e-7);
  }
}

// A resized camera sees every point where the image scaled about the grid's corner puts it:
// (u' + 0.5) = factor (u + 0.5), with pixel centres at integers.
TEST(PinholeCamera, ResizedProjectsWhereTheScaledImageHasThePoint) {
  PinholeCamera camera;
  camera.width = 1281;
  camera.height = 721;
  camera.fx = 900;
  camera.fy = 905;
  camera.cx = 641.3;
  camera.cy = 358.8;
  camera.distortion = {-0.22, 0.05, 0.001, -0.002, 0.0};
  for (const double factor : {0.5, 0.25, 2.0}) {
    const PinholeCamera scaled = camera.resized(factor);
    EXPECT_EQ(scaled.width, int(1281 * factor));
    EXPECT_EQ(scaled.height, int(721 * factor));
    for (const Vector3d& p : {Vector3d(0.3, -0.2, 1.5), Vector3d(-0.4, 0.25, 1.0), Vector3d(0, 0, 2)}) {
      const Vector2d expected = factor * (camera.project(p) + Vector2d::Constant(0.5)) - Vector2d::Constant(0.5);
      EXPECT_EIGEN_NEAR(scaled.project(p), expected, 1e-9);
    }
  }
}

}  // namespace
}  // namespace pantilt
