// RotationAxis: canonical point, rotation about the line, the isometry, the angle derivative.
#include "pantilt/core/rotation_axis.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pantilt/core/units.hpp"
#include "pantilt/sim/presets.hpp"
#include "support/eigen_near.hpp"

namespace pantilt {
namespace {

using Eigen::Vector3d;

Vector3d random_vector(std::mt19937_64& rng, double scale) {
  return Vector3d(sim::uniform(rng, -scale, scale), sim::uniform(rng, -scale, scale),
                  sim::uniform(rng, -scale, scale));
}

TEST(RotationAxis, CanonicalPointIsClosestToOriginAndOnTheSameLine) {
  std::mt19937_64 rng(1);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector3d direction = random_vector(rng, 1.0);
    const Vector3d point = random_vector(rng, 0.5);
    const RotationAxis axis(direction, point);
    EXPECT_NEAR(axis.direction().norm(), 1.0, 1e-15);
    EXPECT_NEAR(axis.point().dot(axis.direction()), 0.0, 1e-15);
    // Same line: the given point lies on it, and no point on it is closer to the origin.
    const Vector3d offset = point - axis.point();
    EXPECT_NEAR(offset.cross(axis.direction()).norm(), 0.0, 1e-14);
    for (const double t : {-0.1, 0.1}) {
      EXPECT_GE((axis.point() + t * axis.direction()).norm(), axis.point().norm());
    }
  }
}

TEST(RotationAxis, RejectsZeroAndNonFiniteDirections) {
  EXPECT_THROW(RotationAxis(Vector3d::Zero(), Vector3d::Zero()), InputError);
  EXPECT_THROW(RotationAxis(Vector3d(NAN, 0, 1), Vector3d::Zero()), InputError);
  EXPECT_THROW(RotationAxis(Vector3d::UnitX(), Vector3d(0, INFINITY, 0)), InputError);
}

TEST(RotationAxis, RotationKeepsTheAxisAndTheDistanceToIt) {
  std::mt19937_64 rng(2);
  for (int trial = 0; trial < 1000; ++trial) {
    const RotationAxis axis(random_vector(rng, 1.0), random_vector(rng, 0.3));
    const Vector3d x = random_vector(rng, 2.0);
    const double angle = sim::uniform(rng, -kPi, kPi);
    const Vector3d y = axis.rotate(x, angle);
    // Points on the axis stay; x keeps its distance to the axis and its height along it.
    EXPECT_EIGEN_NEAR(axis.rotate(axis.point() + 0.7 * axis.direction(), angle),
                      axis.point() + 0.7 * axis.direction(), 1e-14);
    EXPECT_NEAR((y - axis.point()).cross(axis.direction()).norm(),
                (x - axis.point()).cross(axis.direction()).norm(), 1e-13);
    EXPECT_NEAR(y.dot(axis.direction()), x.dot(axis.direction()), 1e-13);
    // The isometry does the same, and its inverse turns back.
    EXPECT_EIGEN_NEAR(axis.isometry(angle) * x, y, 1e-14);
    EXPECT_EIGEN_NEAR(axis.isometry(-angle) * y, x, 1e-13);
    EXPECT_EIGEN_NEAR(axis.reversed().rotate(x, -angle), y, 1e-13);
  }
}

TEST(RotationAxis, TurnsByTheRightHandRule) {
  const RotationAxis z_axis(Vector3d::UnitZ(), Vector3d(1, 2, 5));
  // Canonical point of the z line through (1, 2, 5) is (1, 2, 0); +90 deg takes +x to +y.
  EXPECT_EIGEN_NEAR(z_axis.point(), Vector3d(1, 2, 0), 1e-15);
  EXPECT_EIGEN_NEAR(z_axis.rotate(Vector3d(2, 2, 0), kPi / 2), Vector3d(1, 3, 0), 1e-15);
}

TEST(RotationAxis, DerivativeEqualsNumericDerivative) {
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 1000; ++trial) {
    const RotationAxis axis(random_vector(rng, 1.0), random_vector(rng, 0.3));
    const Vector3d x = random_vector(rng, 2.0);
    const double angle = sim::uniform(rng, -kPi, kPi);
    const double h = 1e-6;
    const Vector3d numeric = (axis.rotate(x, angle + h) - axis.rotate(x, angle - h)) / (2 * h);
    EXPECT_EIGEN_NEAR(axis.derivative_of_turned_point(axis.rotate(x, angle)), numeric, 1e-8);
  }
}

}  // namespace
}  // namespace pantilt
