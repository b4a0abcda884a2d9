// The predicted pointing error (pointing_error.hpp) against Monte Carlo: random rigs whose true
// axes, gains and settling differ from the model by draws of the stated 1-sigma, aimed by the
// model; the RMS miss across the ray against the prediction. And the map's sigma beyond the
// calibrated range grows with the distance.
#include "pantilt/core/pointing_error.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <utility>

#include "pantilt/core/aim.hpp"
#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt {
namespace {

/// The axis turned and moved by draws of its sigmas (per degree of freedom: the sigma over
/// sqrt 2, so the total's RMS is the sigma).
RotationAxis perturbed(const RotationAxis& axis, const JointSigma& sigma, std::mt19937_64& rng) {
  const Eigen::Vector3d n = axis.direction();
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  const double per_dof = 1 / std::sqrt(2.0);
  const Eigen::Vector3d turned =
      n + sim::normal(rng, sigma.direction_rad * per_dof) * u + sim::normal(rng, sigma.direction_rad * per_dof) * v;
  const Eigen::Vector3d moved =
      axis.point() + sim::normal(rng, sigma.point_m * per_dof) * u + sim::normal(rng, sigma.point_m * per_dof) * v;
  return RotationAxis(turned, moved);
}

TEST(PointingError, MatchesTheMissOfRigsDrawnFromTheUncertainty) {
  std::mt19937_64 rng(5);
  double predicted2 = 0.0, observed2 = 0.0, predicted_px2 = 0.0, observed_px2 = 0.0;
  int aims = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    PanTiltModel model = sim::random_model(seed);
    model.pan_servo = model.pan_servo.with_backlash(0);
    model.tilt_servo = model.tilt_servo.with_backlash(0);
    ModelUncertainty u;
    u.pan = {deg_to_rad(sim::uniform(rng, 0.01, 0.1)), sim::uniform(rng, 0.5, 3) * 1e-3, sim::uniform(rng, 0.001, 0.005), 0.0,
             deg_to_rad(sim::uniform(rng, 0.01, 0.05)), {}};
    u.tilt = {deg_to_rad(sim::uniform(rng, 0.01, 0.1)), sim::uniform(rng, 0.5, 3) * 1e-3, sim::uniform(rng, 0.001, 0.005), 0.0,
              deg_to_rad(sim::uniform(rng, 0.01, 0.05)), {}};
    for (int t = 0; t < 5; ++t) {
      const double range_m = sim::uniform(rng, 1.0, 3.0);
      const Eigen::Vector3d target = model.world_from_camera(Eigen::Vector3d(0, 0, range_m), deg_to_rad(sim::uniform(rng, -40, 40)),
                                                             deg_to_rad(sim::uniform(rng, -20, 20)));
      AimOptions options;
      options.uncertainty = u;
      const AimResult aimed = aim(model, target, options);
      ASSERT_EQ(aimed.status, AimStatus::ok);
      ASSERT_TRUE(aimed.predicted_error.has_value());
      double miss2 = 0.0, miss_px2 = 0.0;
      constexpr int kDraws = 300;
      for (int k = 0; k < kDraws; ++k) {
        PanTiltModel truth = model;
        truth.pan_axis = perturbed(model.pan_axis, u.pan, rng);
        truth.tilt_axis = perturbed(model.tilt_axis, u.tilt, rng);
        const double pan = (1 + sim::normal(rng, u.pan.gain_rel)) * model.pan_servo.angle_rad(quantise_pulse_us(aimed.pan_us)) +
                           sim::normal(rng, u.pan.settle_rad);
        const double tilt = (1 + sim::normal(rng, u.tilt.gain_rel)) * model.tilt_servo.angle_rad(quantise_pulse_us(aimed.tilt_us)) +
                            sim::normal(rng, u.tilt.settle_rad);
        const Eigen::Vector3d seen = truth.camera_from_world(target, pan, tilt);
        miss2 += Eigen::Vector2d(seen.x(), seen.y()).squaredNorm();
        miss_px2 += (model.camera.project(seen) - model.camera.principal_point()).squaredNorm();
      }
      const double observed = std::sqrt(miss2 / kDraws) * 1e3, predicted = aimed.predicted_error->sigma_mm;
      EXPECT_GT(observed / predicted, 0.6) << "seed " << seed;
      EXPECT_LT(observed / predicted, 1.5) << "seed " << seed;
      observed2 += observed * observed;
      predicted2 += predicted * predicted;
      observed_px2 += miss_px2 / kDraws;
      predicted_px2 += aimed.predicted_error->sigma_px * aimed.predicted_error->sigma_px;
      ++aims;
    }
  }
  const double ratio = std::sqrt(observed2 / predicted2), ratio_px = std::sqrt(observed_px2 / predicted_px2);
  std::printf("observed / predicted over %d aims: %.3f (mm), %.3f (px)\n", aims, ratio, ratio_px);
  EXPECT_NEAR(ratio, 1.0, 0.15);
  EXPECT_NEAR(ratio_px, 1.0, 0.15);
}

// The map's sigma: the gain's inside the calibrated range, growing beyond it faster than
// linearly; a map without a calibrated range: the gain's alone.
// The intrinsics' covariance (issue 33) takes the chosen ray's uncertainty from the projection
// uncertainty at the pixel: for a lens without distortion and independent fx, fy, cx, cy it is
// the focal and principal sigmas' own; a distortion term's variance widens it towards the
// image's corners and not at its centre.
TEST(PointingError, TheIntrinsicsCovarianceGivesEachPixelsRay) {
  PanTiltModel model = sim::paper_model();
  model.camera.distortion = {0, 0, 0, 0, 0};
  ModelUncertainty plain;
  plain.camera = camera_sigma(0.8, 0.8, 0.5, 0.5);
  ModelUncertainty full = plain;
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  covariance.diagonal().head<4>() << 0.64, 0.64, 0.25, 0.25;
  full.camera.covariance = covariance;
  const PinholeCamera& c = model.camera;
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(c.cx, c.cy), Eigen::Vector2d(100, 900), Eigen::Vector2d(1800, 50)}) {
    const PointingError a = predicted_pointing_error(model, plain, 0.2, -0.1, 1700, 1400, 2.0, pixel);
    const PointingError b = predicted_pointing_error(model, full, 0.2, -0.1, 1700, 1400, 2.0, pixel);
    EXPECT_NEAR(b.sigma_mm / a.sigma_mm, 1.0, 1e-6) << pixel.transpose();
    EXPECT_NEAR(b.sigma_px / a.sigma_px, 1.0, 1e-6) << pixel.transpose();
  }
  full.camera.covariance->diagonal()[4] = 1e-6;  // k1's sigma 0.001
  const Eigen::Vector2d centre(c.cx, c.cy), corner(20, 20);
  EXPECT_NEAR(predicted_pointing_error(model, full, 0.2, -0.1, 1700, 1400, 2.0, centre).sigma_px,
              predicted_pointing_error(model, plain, 0.2, -0.1, 1700, 1400, 2.0, centre).sigma_px, 1e-9);
  EXPECT_GT(predicted_pointing_error(model, full, 0.2, -0.1, 1700, 1400, 2.0, corner).sigma_px,
            predicted_pointing_error(model, plain, 0.2, -0.1, 1700, 1400, 2.0, corner).sigma_px * 1.05);
}

TEST(PointingError, TheMapsSigmaGrowsBeyondTheCalibratedRange) {
  const ServoMap nominal(1500, deg_to_rad(0.09), 500, 2500);
  JointSigma sigma;
  sigma.gain_rel = 0.002;
  EXPECT_NEAR(map_angle_sigma_rad(nominal, sigma, 2000), 0.002 * nominal.angle_rad(2000), 1e-15);
  const ServoMap calibrated = nominal.with_calibrated_range(1250, 1750);
  EXPECT_NEAR(map_angle_sigma_rad(calibrated, sigma, 1700), 0.002 * calibrated.angle_rad(1700), 1e-15);
  const double at_end = map_angle_sigma_rad(calibrated, sigma, 1750);
  const double near = map_angle_sigma_rad(calibrated, sigma, 1850) - at_end;
  const double far = map_angle_sigma_rad(calibrated, sigma, 2150) - at_end;
  EXPECT_GT(near, 0.0);
  EXPECT_GT(far, 4 * near);  // the slope's change beyond the sweep grows with the distance squared
  EXPECT_NEAR(map_angle_sigma_rad(calibrated, sigma, 1150), map_angle_sigma_rad(calibrated, sigma, 1850), 1e-12);
}

TEST(PointingError, ALinesUnseenBendGrowsFromRestACurvesFromTheRangesEnd) {
  // With the calibrated slope exact, what is left beyond the range is the prior's bow v (2.5 %
  // of the slope over the half-travel of 1000 us): a line, whose range may hide a bend, departs
  // from the servo by 0.5 v (x^2 - a^2) at x us from rest (a = 250 us, the range's end); a curve,
  // which followed the bend to the range's end, by 0.5 v d^2 at d us beyond it.
  const ServoMap line = ServoMap(1500, deg_to_rad(0.09), 500, 2500).with_calibrated_range(1250, 1750);
  ServoCurve nearly_straight;
  nearly_straight.scale_us = 1000;
  nearly_straight.coefficients_rad = {1e-12};
  const ServoMap curve = line.with_curve(nearly_straight);
  const JointSigma exact;  // no gain, bend or settling sigma
  const double v = 0.025 * deg_to_rad(0.09) / 1000;
  EXPECT_NEAR(map_angle_sigma_rad(line, exact, 2150), 0.5 * v * (650.0 * 650.0 - 250.0 * 250.0), 1e-9);
  EXPECT_NEAR(map_angle_sigma_rad(curve, exact, 2150), 0.5 * v * 400.0 * 400.0, 1e-9);
  EXPECT_NEAR(map_angle_sigma_rad(line, exact, 850), map_angle_sigma_rad(line, exact, 2150), 1e-12);
  EXPECT_EQ(map_angle_sigma_rad(line, exact, 1750), 0.0);
}

TEST(PointingError, BeyondTheSweepItsOwnBowWeighsAgainstThePriorAndItsSBendGrowsAsTheCube) {
  // The range 1200..1750 us (a = 300 us, the farther end from rest), the prior's bow v (2.5 % of
  // the slope over the half-travel of 1000 us), whose term at a is t = 0.5 v a^2.
  const ServoMap line = ServoMap(1500, deg_to_rad(0.09), 500, 2500).with_calibrated_range(1200, 1750);
  const double v = 0.025 * deg_to_rad(0.09) / 1000;
  const double t = 0.5 * v * 300 * 300;
  const JointSigma prior;  // no sweep bends: the prior alone
  const auto bow_only = [&](double scale, double pulse) {
    const double far = std::abs(pulse - 1500), edge = pulse > 1500 ? 250.0 : 300.0;
    return 0.5 * scale * v * (far * far - edge * edge);
  };
  EXPECT_NEAR(map_angle_sigma_rad(line, prior, 2150), bow_only(1.0, 2150), 1e-12);
  // A sweep that measured no bow with a sigma of t: the posterior's RMS sqrt(w s^2) = t / sqrt 2
  // (w = 1/2); one that measured 3t with that sigma: sqrt((1.5 t)^2 + t^2 / 2) = 1.58 t.
  JointSigma flat;
  flat.sweep.bow_sigma_rad = t;
  EXPECT_NEAR(map_angle_sigma_rad(line, flat, 2150), bow_only(std::sqrt(0.5), 2150), 1e-12);
  JointSigma bowed = flat;
  bowed.sweep.bow_rad = -3 * t;
  EXPECT_NEAR(map_angle_sigma_rad(line, bowed, 800), bow_only(std::sqrt(2.25 + 0.5), 800), 1e-12);
  // A sweep that cannot tell (its sigma 100 t) leaves the prior, within 0.01 %.
  JointSigma blind;
  blind.sweep.bow_sigma_rad = 100 * t;
  EXPECT_NEAR(map_angle_sigma_rad(line, blind, 2150), bow_only(1.0, 2150), 1e-4 * bow_only(1.0, 2150));
  // An S-bend of c = 0.1 deg +- 0.06 at a: c^2 - s^2 = (0.08 deg)^2 grows beyond the range as
  // 0.08 deg |(u^3 - u) - (u_e^3 - u_e)|, u = x / a, in quadrature with the bow; nothing inside
  // the range; one within its sigma (c^2 < s^2) adds nothing.
  JointSigma s_bent = flat;
  s_bent.sweep.s_bend_rad = deg_to_rad(0.1);
  s_bent.sweep.s_bend_sigma_rad = deg_to_rad(0.06);
  const auto cubic = [](double x_us) { return std::pow(x_us / 300, 3) - x_us / 300; };
  for (const auto& [pulse, edge] : {std::pair{2150.0, 250.0}, std::pair{800.0, 300.0}}) {
    const double far = std::abs(pulse - 1500);
    const double s = deg_to_rad(0.08) * std::abs(cubic(far) - cubic(edge));
    EXPECT_NEAR(map_angle_sigma_rad(line, s_bent, pulse), std::hypot(bow_only(std::sqrt(0.5), pulse), s), 1e-9) << pulse;
  }
  EXPECT_EQ(map_angle_sigma_rad(line, s_bent, 1700), 0.0);
  JointSigma within = flat;
  within.sweep.s_bend_rad = deg_to_rad(0.05);
  within.sweep.s_bend_sigma_rad = deg_to_rad(0.06);
  EXPECT_EQ(map_angle_sigma_rad(line, within, 2150), map_angle_sigma_rad(line, flat, 2150));
  // At 0.6 of the half-travel (2100 us) that S-bend is 0.50 deg, 2x the flat sweep's bow.
  EXPECT_GT(map_angle_sigma_rad(line, s_bent, 2100), 2 * map_angle_sigma_rad(line, flat, 2100));
}

}  // namespace
}  // namespace pantilt
