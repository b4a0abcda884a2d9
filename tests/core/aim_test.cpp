// Aiming: forward(inverse(t)) puts t on the requested ray, over many random rigs and the
// paper's geometry; the analytic Jacobian; the choice among solutions; the failure statuses.
#include "pantilt/core/aim.hpp"

// The solvers' parts, which these tests check one by one (detail headers meant for that).
#include "pantilt/core/detail/aim_residual.hpp"
#include "pantilt/core/detail/aim_solvers.hpp"
#include "pantilt/core/detail/two_rotations.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <random>
#include <tuple>

#include "pantilt/sim/presets.hpp"
#include "support/eigen_near.hpp"

namespace pantilt {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

struct Reachable {
  Vector3d target;
  Vector2d pixel;
  JointAngles pose;
};

/// A target made by forward kinematics from a random pose within the limits (so reachable by
/// construction) through a random pixel (or the principal point) at 0.45..8 m.
Reachable reachable_target(const PanTiltModel& model, std::mt19937_64& rng, bool any_pixel) {
  Reachable r;
  r.pose = {sim::uniform(rng, model.pan_servo.min_rad(), model.pan_servo.max_rad()),
            sim::uniform(rng, model.tilt_servo.min_rad(), model.tilt_servo.max_rad())};
  r.pixel = any_pixel ? Vector2d(sim::uniform(rng, 0, model.camera.width - 1),
                                 sim::uniform(rng, 0, model.camera.height - 1))
                      : model.camera.principal_point();
  const double range = sim::uniform(rng, 0.45, 8.0);
  r.target = model.world_from_camera(range * model.camera.ray(r.pixel), r.pose.pan_rad, r.pose.tilt_rad);
  return r;
}

/// A miss of 1e-9 m at 0.45 m seen by a focal length up to 2300 px is at most 5e-6 px.
constexpr double kPixelTolerance = 1e-5;

/// The target lands on the pixel at the returned pose: its reprojection error in pixels.
double pixel_error(const PanTiltModel& model, const AimResult& result, const Reachable& r) {
  const Vector3d seen = model.camera_from_world(r.target, result.pan_rad, result.tilt_rad);
  return (model.camera.project(seen) - r.pixel).norm();
}

TEST(Aim, AnalyticJacobianEqualsNumeric) {
  std::mt19937_64 rng(10);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    const Vector3d ray = model.camera.ray(Vector2d(sim::uniform(rng, 0, 600), sim::uniform(rng, 0, 400)));
    const Vector3d target(0.2, -0.1, 2.0);
    const Vector3d theta(sim::uniform(rng, -1.5, 1.5), sim::uniform(rng, -0.8, 0.8), sim::uniform(rng, 0.4, 8));
    const Eigen::Matrix3d analytic = aim_detail::evaluate(model, ray, target, theta).jacobian;
    Eigen::Matrix3d numeric;
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      const Vector3d step = Vector3d::Unit(i) * h;
      numeric.col(i) = (aim_detail::evaluate(model, ray, target, theta + step).residual -
                        aim_detail::evaluate(model, ray, target, theta - step).residual) /
                       (2 * h);
    }
    EXPECT_EIGEN_NEAR(analytic, numeric, 1e-7);
  }
}

TEST(Aim, TwoRotationClosedFormIsExact) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 1000; ++trial) {
    const Vector3d a = sim::skewed(rng, Vector3d::UnitY(), 0.3);
    const Vector3d b = sim::skewed(rng, Vector3d::UnitX(), 0.3);
    const Vector3d u = sim::skewed(rng, Vector3d::UnitZ(), 0.5);
    const double alpha = sim::uniform(rng, -kPi, kPi);
    const double beta = sim::uniform(rng, -1.0, 1.0);
    const RotationAxis pan(a, Vector3d::Zero());
    const RotationAxis tilt(b, Vector3d::Zero());
    const Vector3d v = pan.rotation(alpha) * tilt.rotation(beta) * u;
    const aim_detail::TwoRotations solutions = aim_detail::solve_two_rotations(aim_detail::AxisPair(a, b), u, v);
    ASSERT_GE(solutions.count, 1);
    for (int i = 0; i < solutions.count; ++i) {
      const JointAngles s = solutions.solutions[std::size_t(i)].angles();
      EXPECT_EIGEN_NEAR((pan.rotation(s.pan_rad) * tilt.rotation(s.tilt_rad) * u).eval(), v, 1e-12);
    }
  }
}

TEST(Aim, NewtonHitsEveryReachableTargetOnRandomRigsThroughAnyPixel) {
  std::mt19937_64 rng(12);
  int solved = 0;
  int total = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    for (int trial = 0; trial < 50; ++trial) {
      const Reachable r = reachable_target(model, rng, /*any_pixel=*/true);
      AimOptions options;
      options.pixel = r.pixel;
      options.from = r.pose;  // the generating pose is then the nearest solution
      const AimResult result = aim(model, r.target, options);
      ++total;
      ASSERT_EQ(result.status, AimStatus::ok) << "rig " << seed << " trial " << trial << ": " << result.message;
      EXPECT_LT(result.residual_m, 1e-9);
      EXPECT_LT(pixel_error(model, result, r), kPixelTolerance);
      EXPECT_NEAR(result.pan_rad, r.pose.pan_rad, 1e-6);
      EXPECT_NEAR(result.tilt_rad, r.pose.tilt_rad, 1e-6);
      EXPECT_NEAR(result.pan_us, model.pan_servo.pulse_us(r.pose.pan_rad), 1e-3);
      solved += result.status == AimStatus::ok;
    }
  }
  EXPECT_EQ(solved, total);
}

/// The model with both servo maps bent by up to ~2 deg over a random calibrated range (the
/// chord slope beyond it), and backlash.
PanTiltModel bent_model(std::uint64_t seed, std::mt19937_64& rng) {
  PanTiltModel model = sim::random_model(seed);
  for (ServoMap* map : {&model.pan_servo, &model.tilt_servo}) {
    const double low = sim::uniform(rng, map->min_us(), map->rest_us() - 50);
    const double high = sim::uniform(rng, map->rest_us() + 50, map->max_us());
    ServoCurve curve;
    curve.scale_us = std::max(map->rest_us() - low, high - map->rest_us());
    for (int k = 0; k < 3; ++k) curve.coefficients_rad.push_back(deg_to_rad(sim::uniform(rng, -0.6, 0.6)));
    *map = map->with_backlash(sim::uniform(rng, 0, 5)).with_calibrated_range(low, high).with_curve(curve);
  }
  return model;
}

// Through bending maps: the IK works in angles, the pulses come from the maps' inverse, so a
// servo arriving from below at the pulses settles on the angles to 1e-9 us of pulse, and the
// target lands on its pixel as on a straight map.
TEST(Aim, NewtonAimsThroughBendingServoMapsExactly) {
  std::mt19937_64 rng(21);
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const PanTiltModel model = bent_model(seed, rng);
    for (int trial = 0; trial < 20; ++trial) {
      const Reachable r = reachable_target(model, rng, /*any_pixel=*/true);
      AimOptions options;
      options.pixel = r.pixel;
      options.from = r.pose;
      const AimResult result = aim(model, r.target, options);
      ASSERT_EQ(result.status, AimStatus::ok) << "rig " << seed << " trial " << trial << ": " << result.message;
      EXPECT_LT(result.residual_m, 1e-9);
      EXPECT_LT(pixel_error(model, result, r), kPixelTolerance);
      for (const auto& [map, pulse_us, angle_rad] : {std::tuple{&model.pan_servo, result.pan_us, result.pan_rad},
                                                     std::tuple{&model.tilt_servo, result.tilt_us, result.tilt_rad}}) {
        const double settled_us = pulse_us - map->backlash_us() / 2;
        EXPECT_NEAR(map->angle_rad(settled_us), angle_rad, 1e-9 * map->slope_rad_per_us(settled_us));
        EXPECT_EQ(result.warning.empty(), model.pan_servo.pulse_calibrated(result.pan_us) &&
                                              model.tilt_servo.pulse_calibrated(result.tilt_us));
      }
    }
  }
}

// newton answers most targets through the pan equation (one unknown) and leaves the rest to
// the full three-dimensional search; both must give the same pose wherever the first answers,
// and the full search alone must still hit every target, since it is what the hard cases get.
TEST(Aim, PanEquationAndFullSearchAgreeOnRandomRigs) {
  std::mt19937_64 rng(18);
  int answered = 0;
  int total = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    for (int trial = 0; trial < 50; ++trial) {
      const Reachable r = reachable_target(model, rng, /*any_pixel=*/true);
      AimOptions options;
      options.pixel = r.pixel;
      options.from = r.pose;
      const Vector3d ray = model.camera.ray(r.pixel);
      const aim_detail::TurnPair from{aim_detail::Turn::of(r.pose.pan_rad), aim_detail::Turn::of(r.pose.tilt_rad)};
      const AimResult full = aim_detail::aim_newton_search(model, ray, r.target, options, from, 0);
      ++total;
      ASSERT_EQ(full.status, AimStatus::ok) << "rig " << seed << " trial " << trial << ": " << full.message;
      EXPECT_LT(full.residual_m, 1e-9);
      EXPECT_NEAR(full.pan_rad, r.pose.pan_rad, 1e-6);
      EXPECT_NEAR(full.tilt_rad, r.pose.tilt_rad, 1e-6);
      int iterations = 0;
      const std::optional<AimResult> fast =
          aim_detail::aim_pan_equation(model, ray, r.target, options, from, iterations);
      if (!fast) continue;
      ++answered;
      EXPECT_EQ(fast->status, AimStatus::ok);
      EXPECT_LT(fast->residual_m, 1e-9);
      EXPECT_LT(pixel_error(model, *fast, r), kPixelTolerance);
      EXPECT_NEAR(fast->pan_rad, full.pan_rad, 1e-6);
      EXPECT_NEAR(fast->tilt_rad, full.tilt_rad, 1e-6);
      EXPECT_NEAR(fast->range_m, full.range_m, 1e-6);
      EXPECT_NEAR(fast->pan_us, full.pan_us, 1e-3);
    }
  }
  // Beyond 0.45 m the far root is the only one in front of the camera (the target is farther
  // from the tilt axis point than the optical centre is), so the pan equation should answer all.
  EXPECT_EQ(answered, total);
}

// Closer than the spec's 0.45 m, down to 2 cm: a ray can pass through the target at two
// ranges, and the pan equation declines where the near one is in front of the camera. Every
// answer must still land, and the generating pose is found as often as the full search alone
// found it (95.9 % of these targets before the pan equation; 97.8 % with it).
TEST(Aim, NewtonLandsOnTargetsNearerThanTheAxisOffsets) {
  std::mt19937_64 rng(19);
  int at_pose = 0;
  int total = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    for (int trial = 0; trial < 50; ++trial) {
      Reachable r = reachable_target(model, rng, /*any_pixel=*/true);
      const double range = sim::uniform(rng, 0.02, 0.3);
      r.target = model.world_from_camera(range * model.camera.ray(r.pixel), r.pose.pan_rad, r.pose.tilt_rad);
      AimOptions options;
      options.pixel = r.pixel;
      options.from = r.pose;
      const AimResult result = aim(model, r.target, options);
      ++total;
      if (result.status != AimStatus::ok) continue;
      EXPECT_LT(result.residual_m, 1e-9);
      EXPECT_GT(result.range_m, 0.0);
      EXPECT_LT(pixel_error(model, result, r), 1e-3);  // 1e-9 m at 2 cm, seen at up to 2300 px
      at_pose += std::abs(result.pan_rad - r.pose.pan_rad) < 1e-6 && std::abs(result.tilt_rad - r.pose.tilt_rad) < 1e-6;
    }
  }
  EXPECT_GT(at_pose, total * 95 / 100);
}

TEST(Aim, NewtonOnPaperGeometryConvergesWithinEightIterationsFromRest) {
  const PanTiltModel model = sim::paper_model();
  std::mt19937_64 rng(13);
  int max_iterations = 0;
  for (int trial = 0; trial < 5000; ++trial) {
    const Reachable r = reachable_target(model, rng, /*any_pixel=*/false);
    const AimResult result = aim(model, r.target);
    ASSERT_EQ(result.status, AimStatus::ok) << "trial " << trial << ": " << result.message;
    EXPECT_LT(result.residual_m, 1e-9);
    EXPECT_LT(pixel_error(model, result, r), kPixelTolerance);
    max_iterations = std::max(max_iterations, result.iterations);
  }
  EXPECT_LE(max_iterations, 8);
}

TEST(Aim, JacobianTransposeIsThePapersBaseline) {
  const PanTiltModel model = sim::paper_model();
  std::mt19937_64 rng(14);
  int ok = 0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const Reachable r = reachable_target(model, rng, /*any_pixel=*/false);
    AimOptions options;
    options.solver = AimSolver::jacobian_transpose;
    const AimResult result = aim(model, r.target, options);
    if (result.status == AimStatus::ok) {
      ++ok;
      // It stops at 1 mm, so the target lands within 1 mm of the ray point.
      EXPECT_LT(result.residual_m, 1e-3);
      EXPECT_LE(result.iterations, 100);
    } else {
      EXPECT_FALSE(result.message.empty());
    }
  }
  // The paper's algorithm is slow but mostly gets there; record the rate it reaches.
  EXPECT_GT(ok, trials * 8 / 10);
}

TEST(Aim, IdealSolverIsExactOnAnIdealRigAndMissesOnASkewedOne) {
  const PanTiltModel skewed = sim::paper_model();
  const PanTiltModel ideal = ideal_counterpart(skewed);
  std::mt19937_64 rng(15);
  AimOptions options;
  options.solver = AimSolver::ideal;
  double worst_ideal = 0.0;
  double mean_miss_on_skewed = 0.0;
  const int trials = 1000;
  for (int trial = 0; trial < trials; ++trial) {
    const Reachable on_ideal = reachable_target(ideal, rng, false);
    const AimResult exact = aim(ideal, on_ideal.target, options);
    ASSERT_EQ(exact.status, AimStatus::ok);
    worst_ideal = std::max(worst_ideal, exact.residual_m);
    const Reachable on_skewed = reachable_target(skewed, rng, false);
    mean_miss_on_skewed += aim(skewed, on_skewed.target, options).residual_m / trials;
  }
  EXPECT_LT(worst_ideal, 1e-12);
  // The paper's axes pass ~10 cm from the optical centre and are skewed by ~10 deg: centimetres.
  EXPECT_GT(mean_miss_on_skewed, 0.01);
}

TEST(Aim, ChoosesTheSolutionNearestTheCurrentPose) {
  // Wide limits so both branches, (pan, tilt) and about (pan + pi, pi - tilt), are allowed.
  PanTiltModel model = sim::random_model(16);
  model.pan_servo = sim::hobby_servo(179.0, 0.2);
  model.tilt_servo = sim::hobby_servo(179.0, 0.2);
  const Vector3d target(0.5, -1.0, 2.0);
  AimOptions options;
  const AimResult near_rest = aim(model, target, options);
  ASSERT_EQ(near_rest.status, AimStatus::ok) << near_rest.message;
  EXPECT_LT(std::abs(near_rest.pan_rad), 1.0);
  options.from = {near_rest.pan_rad > 0 ? near_rest.pan_rad - kPi : near_rest.pan_rad + kPi,
                  near_rest.tilt_rad > 0 ? kPi - near_rest.tilt_rad : -kPi - near_rest.tilt_rad};
  const AimResult flipped = aim(model, target, options);
  ASSERT_EQ(flipped.status, AimStatus::ok) << flipped.message;
  EXPECT_GT(std::abs(flipped.pan_rad - near_rest.pan_rad), 2.0);
  EXPECT_LT(flipped.residual_m, 1e-9);
  EXPECT_LT(aim_detail::pose_distance({flipped.pan_rad, flipped.tilt_rad}, options.from), 0.5);
}

TEST(Aim, TargetBeyondTheServoLimitsIsOutOfLimits) {
  const PanTiltModel model = sim::paper_model();
  for (const AimSolver solver : {AimSolver::newton, AimSolver::ideal}) {
    AimOptions options;
    options.solver = solver;
    // Behind and to the side: pan would need about -120 deg; the servo allows +-90.
    const AimResult result = aim(model, Vector3d(-2.0, 0.0, -1.0), options);
    EXPECT_EQ(result.status, AimStatus::out_of_limits) << to_string(solver);
    EXPECT_NE(result.message.find("limits"), std::string::npos) << result.message;
  }
  // Above the tilt range: 60 deg up with tilt limited to +-45 deg.
  const AimResult too_high = aim(model, Vector3d(0.0, -3.4, 2.0));
  EXPECT_EQ(too_high.status, AimStatus::out_of_limits) << too_high.message;
}

TEST(Aim, TargetInsideTheAxisOffsetsIsUnreachable) {
  // The optical axis always stays 10 cm to the side of the pan axis (pan axis along y through
  // x = 0.1, tilt about the camera's x): a target on the pan axis can never be on the ray.
  PinholeCamera camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = camera.fy = 500;
  camera.cx = 319.5;
  camera.cy = 239.5;
  const PanTiltModel model{RotationAxis(Vector3d::UnitY(), Vector3d(0.1, 0, 0)),
                            RotationAxis(Vector3d::UnitX(), Vector3d::Zero()), sim::hobby_servo(90),
                            sim::hobby_servo(45), camera};
  const AimResult result = aim(model, Vector3d(0.1, 0.3, 0.0));
  EXPECT_EQ(result.status, AimStatus::unreachable) << result.message;
  EXPECT_NE(result.message.find("offsets"), std::string::npos) << result.message;
  EXPECT_NEAR(result.residual_m, 0.1, 1e-6);  // the closest the ray gets to the target
}

TEST(Aim, NonFiniteTargetOrAPixelWithoutARayIsAnInputError) {
  const PanTiltModel paper = sim::paper_model();
  EXPECT_THROW(aim(paper, Vector3d(NAN, 0, 1)), InputError);
  AimOptions outside;
  outside.pixel = Eigen::Vector2d(-100, -100);
  EXPECT_THROW(aim(paper, Vector3d(0, 0, 2), outside), InputError);
  // k1 = -1 folds the lens' map at r = 1/sqrt(3): pixels beyond u = cx + fx * 2 / (3 sqrt(3))
  // have no ray. Every pixel left of the fold aims; every one right of it is refused, never a
  // wrong ray answered "ok".
  PanTiltModel folded = paper;
  folded.camera.distortion = {-1.0, 0, 0, 0, 0};
  const double fold_u = folded.camera.cx + folded.camera.fx * 2.0 / (3.0 * std::sqrt(3.0));
  for (double u = fold_u - 40; u < folded.camera.width; u += 7.3) {
    AimOptions at;
    at.pixel = Eigen::Vector2d(u, folded.camera.cy);
    if (u < fold_u - 0.5) {
      const AimResult r = aim(folded, Vector3d(0.2, 0.1, 2.5), at);
      EXPECT_EQ(r.status, AimStatus::ok) << u;
      EXPECT_LT(r.residual_m, 1e-6) << u;
    } else if (u > fold_u + 0.5) {
      EXPECT_THROW(aim(folded, Vector3d(0.2, 0.1, 2.5), at), InputError) << u;
    }
  }
}

TEST(Aim, TrackingAimsAtWhatThePixelSawAtDepth) {
  const PanTiltModel model = sim::random_model(17);
  const JointAngles current{0.3, -0.2};
  const Vector3d world_point(0.4, 0.1, 1.5);
  const Vector3d seen = model.camera_from_world(world_point, current.pan_rad, current.tilt_rad);
  const Vector2d pixel = model.camera.project(seen);
  const TrackResult tracked = track(model, current, pixel, seen.z());
  EXPECT_EIGEN_NEAR(tracked.target_world_m, world_point, 1e-12);
  ASSERT_EQ(tracked.aim.status, AimStatus::ok);
  const Vector3d after = model.camera_from_world(world_point, tracked.aim.pan_rad, tracked.aim.tilt_rad);
  EXPECT_EIGEN_NEAR(model.camera.project(after), model.camera.principal_point(), 1e-6);
}

}  // namespace
}  // namespace pantilt

namespace pantilt {
namespace {

// A pulse beyond the pulses the calibration saw: the aim is made (status ok) with a warning
// naming the servo, its pulse and the range; inside it, or with the range unknown, none.
TEST(Aim, APulseOutsideTheCalibratedRangeIsAimedWithAWarning) {
  PanTiltModel model = sim::paper_model();
  const Eigen::Vector3d far_right(1.8, 0.0, 2.0);  // about 42 deg of pan
  const AimResult unknown = aim(model, far_right);
  ASSERT_EQ(unknown.status, AimStatus::ok);
  EXPECT_TRUE(unknown.warning.empty());
  model.pan_servo = model.pan_servo.with_calibrated_range(1280.0, 1720.0);
  model.tilt_servo = model.tilt_servo.with_calibrated_range(1380.0, 1620.0);
  const AimResult outside = aim(model, far_right);
  ASSERT_EQ(outside.status, AimStatus::ok);
  EXPECT_EQ(outside.pan_us, unknown.pan_us);
  EXPECT_NE(outside.warning.find("pan pulse"), std::string::npos) << outside.warning;
  EXPECT_NE(outside.warning.find("(1280.0..1720.0 us): its map is extrapolated there"), std::string::npos) << outside.warning;
  EXPECT_EQ(outside.warning.find("tilt"), std::string::npos) << outside.warning;
  EXPECT_TRUE(aim(model, Eigen::Vector3d(0.2, 0.1, 2.0)).warning.empty());
}

}  // namespace
}  // namespace pantilt
