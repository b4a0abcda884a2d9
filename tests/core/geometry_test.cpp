// The geometry kernel (core/detail/geometry.hpp) with double, float and ceres::Jet over random
// rigs: the turn about a line, the pan-then-tilt chain and the distortion model keep their
// properties; a Jet's value is the double evaluation (to rounding: Eigen vectorises some double
// products that it does not for Jets); its derivatives are the analytic ones the core types state (RotationAxis's
// derivative_of_turned_point, PinholeCamera's distortion_jacobian) and the numeric ones.
#include "pantilt/core/detail/geometry.hpp"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/sim/random.hpp"
#include "support/eigen_near.hpp"

namespace pantilt::detail {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Jet = ceres::Jet<double, 4>;

Vector3d random_vector(sim::Rng& rng, double scale) {
  return Vector3d(sim::uniform(rng, -scale, scale), sim::uniform(rng, -scale, scale), sim::uniform(rng, -scale, scale));
}

template <typename T>
Vector3<T> cast(const Vector3d& v) {
  return Vector3<T>(T(v.x()), T(v.y()), T(v.z()));
}

TEST(Geometry, TheTurnAboutALineKeepsItsPropertiesWithDoubleAndFloat) {
  sim::Rng rng(271);
  for (int trial = 0; trial < 200; ++trial) {
    const Vector3d o = random_vector(rng, 0.3);
    const Vector3d n = random_vector(rng, 1.0).normalized();
    const Vector3d x = random_vector(rng, 2.0);
    const double a = sim::uniform(rng, -3.0, 3.0);
    const Vector3d y = turn_about_line(o, n, a, x);
    // The distance to the line and the position along it are kept; turning back returns x.
    const auto off_line = [&](const Vector3d& p) { return ((p - o) - n * n.dot(p - o)).norm(); };
    EXPECT_NEAR(off_line(y), off_line(x), 1e-14);
    EXPECT_NEAR(n.dot(y - o), n.dot(x - o), 1e-14);
    EXPECT_EIGEN_NEAR(turn_about_line(o, n, -a, y), x, 1e-14);
    // The matrix form is a rotation and turns as the vector form does.
    const Matrix3<double> r = rotation_matrix(n, std::cos(a), std::sin(a));
    EXPECT_EIGEN_NEAR((r * r.transpose()).eval(), Eigen::Matrix3d::Identity(), 4e-15);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);
    EXPECT_EIGEN_NEAR((o + r * (x - o)).eval(), y, 1e-15);
    // Right-handed: a quarter turn about z takes x to y.
    EXPECT_EIGEN_NEAR(turn_vector(Vector3d::UnitZ(), Vector3d::UnitX(), 0.0, 1.0), Vector3d::UnitY(), 0.0);
    // In float, the same to float's precision.
    const Vector3<float> yf = turn_about_line(cast<float>(o), cast<float>(n), float(a), cast<float>(x));
    EXPECT_LT((yf.cast<double>() - y).norm(), 1e-5 * (1.0 + x.norm()));
  }
}

TEST(Geometry, AJetTurnsAsTheDoubleDoesAndDifferentiatesAsRotationAxisSays) {
  sim::Rng rng(272);
  for (int trial = 0; trial < 100; ++trial) {
    const RotationAxis axis(random_vector(rng, 1.0), random_vector(rng, 0.3));
    const Vector3d x = random_vector(rng, 2.0);
    const double a = sim::uniform(rng, -3.0, 3.0);
    // Differentiate with respect to the angle (the Jet's part 0).
    const Jet angle(a, 0);
    const Vector3<Jet> y = turn_about_line(cast<Jet>(axis.point()), cast<Jet>(axis.direction()), angle, cast<Jet>(x));
    const Vector3d value(y.x().a, y.y().a, y.z().a);
    const Vector3d derivative(y.x().v[0], y.y().v[0], y.z().v[0]);
    EXPECT_EIGEN_NEAR(value, axis.rotate(x, a), 1e-15);
    EXPECT_EIGEN_NEAR(derivative, axis.derivative_of_turned_point(value), 1e-13);
  }
}

TEST(Geometry, ThePanThenTiltChainInvertsAndIsPanTiltModels) {
  sim::Rng rng(273);
  for (int trial = 0; trial < 100; ++trial) {
    const RotationAxis pan(random_vector(rng, 1.0), random_vector(rng, 0.1));
    const RotationAxis tilt(random_vector(rng, 1.0), random_vector(rng, 0.1));
    PanTiltModel model;
    model.pan_axis = pan;
    model.tilt_axis = tilt;
    const Vector3d p = random_vector(rng, 3.0);
    const double a = sim::uniform(rng, -1.5, 1.5);
    const double b = sim::uniform(rng, -1.0, 1.0);
    const Vector3d seen = camera_from_world(pan.point(), pan.direction(), tilt.point(), tilt.direction(), a, b, p);
    EXPECT_EIGEN_NEAR(world_from_camera(pan.point(), pan.direction(), tilt.point(), tilt.direction(), a, b, seen), p, 1e-13);
    // Tilt first, then pan: the world point is turned back about pan, then about tilt.
    EXPECT_EIGEN_NEAR(seen, tilt.rotate(pan.rotate(p, -a), -b), 1e-15);
    EXPECT_EQ(seen, model.camera_from_world(p, a, b));
    EXPECT_EIGEN_NEAR((model.world_T_camera(a, b).inverse() * p).eval(), seen, 1e-13);
    // With Jets over the two angles: the value, and the derivatives the numeric ones.
    const Vector3<Jet> jet = camera_from_world(cast<Jet>(pan.point()), cast<Jet>(pan.direction()), cast<Jet>(tilt.point()),
                                               cast<Jet>(tilt.direction()), Jet(a, 0), Jet(b, 1), cast<Jet>(p));
    const double h = 1e-6;
    const Vector3d d_pan = (model.camera_from_world(p, a + h, b) - model.camera_from_world(p, a - h, b)) / (2 * h);
    const Vector3d d_tilt = (model.camera_from_world(p, a, b + h) - model.camera_from_world(p, a, b - h)) / (2 * h);
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(jet[i].a, seen[i], 1e-15 * (1 + p.norm()));
      EXPECT_NEAR(jet[i].v[0], d_pan[i], 1e-8);
      EXPECT_NEAR(jet[i].v[1], d_tilt[i], 1e-8);
    }
  }
}

TEST(Geometry, TheDistortionModelIsOpenCvsAndItsJetDerivativeIsTheCamerasJacobian) {
  sim::Rng rng(274);
  // Without distortion the map is the identity; the centre never moves.
  const double none[5] = {0, 0, 0, 0, 0};
  EXPECT_EIGEN_NEAR(distort(none, 0.3, -0.2), Vector2d(0.3, -0.2), 0.0);
  for (int trial = 0; trial < 100; ++trial) {
    PinholeCamera camera;
    camera.width = 1280;
    camera.height = 720;
    camera.fx = sim::uniform(rng, 500, 1500);
    camera.fy = camera.fx * sim::uniform(rng, 0.98, 1.02);
    camera.cx = sim::uniform(rng, 600, 680);
    camera.cy = sim::uniform(rng, 330, 390);
    camera.distortion = {sim::uniform(rng, -0.3, 0.1), sim::uniform(rng, -0.05, 0.1), sim::uniform(rng, -1e-3, 1e-3),
                         sim::uniform(rng, -1e-3, 1e-3), sim::uniform(rng, -0.01, 0.01)};
    const double x = sim::uniform(rng, -0.6, 0.6);
    const double y = sim::uniform(rng, -0.4, 0.4);
    EXPECT_EIGEN_NEAR(distort(camera.distortion.data(), 0.0, 0.0), Vector2d::Zero(), 0.0);
    // OpenCV's formula, written out here once more as the reference.
    const auto& [k1, k2, p1, p2, k3] = camera.distortion;
    const double r2 = x * x + y * y;
    const double radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 * r2 * r2;
    const Vector2d expected(x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
                            y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y);
    EXPECT_EIGEN_NEAR(distort(camera.distortion.data(), x, y), expected, 1e-15);
    // The Jet derivative with respect to (x, y) is PinholeCamera's analytic Jacobian.
    Jet k[5];
    for (int i = 0; i < 5; ++i) k[i] = Jet(camera.distortion[std::size_t(i)]);
    const Vector2<Jet> d = distort(k, Jet(x, 0), Jet(y, 1));
    const Eigen::Matrix2d jacobian = camera.distortion_jacobian(Vector2d(x, y));
    EXPECT_NEAR(d.x().a, camera.distort(Vector2d(x, y)).x(), 1e-16);
    EXPECT_NEAR(d.x().v[0], jacobian(0, 0), 1e-13);
    EXPECT_NEAR(d.x().v[1], jacobian(0, 1), 1e-13);
    EXPECT_NEAR(d.y().v[0], jacobian(1, 0), 1e-13);
    EXPECT_NEAR(d.y().v[1], jacobian(1, 1), 1e-13);
    // project: the camera's, and its inverse on the ray.
    const Vector3d point(x * 2.0, y * 2.0, 2.0);
    Jet intrinsics[4] = {Jet(camera.fx), Jet(camera.fy), Jet(camera.cx), Jet(camera.cy)};
    const Vector2<Jet> pixel = project(intrinsics[0], intrinsics[1], intrinsics[2], intrinsics[3], k, cast<Jet>(point));
    EXPECT_EIGEN_NEAR(Vector2d(pixel.x().a, pixel.y().a), camera.project(point), 1e-12);
    EXPECT_EIGEN_NEAR(camera.undistort_pixel(camera.project(point)), Vector2d(x, y), 1e-12);
  }
}

}  // namespace
}  // namespace pantilt::detail
