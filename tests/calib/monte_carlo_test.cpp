// Calibration on the noisy paper preset, Monte Carlo over seeds: the rigid and refined fits' reported
// sigmas match their spread, they beat the paper's closed form, the true gains lie within 3 sigma,
// and its robust loss holds against gross outliers; the forecast of further board placements. Labelled slow: run in the dev pass only.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iostream>
#include <string>
#include <sstream>
#include <tuple>

#include "calib/sweep_input.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/pipeline/placement_forecast.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::calib {
namespace {

struct Spread {
  double sum_squares = 0.0;
  double sum_reported = 0.0;
  int n = 0;
  void add(double error, double reported) {
    sum_squares += error * error;
    sum_reported += reported;
    ++n;
  }
  double rms() const { return std::sqrt(sum_squares / n); }
  double mean_reported() const { return sum_reported / n; }
};

/// Both axes' direction (deg) and point (mm) errors against the truth, with their reported
/// sigmas; `direction` may be null.
void add_axes(const Result& r, const sim::Scenario& s, Spread* direction, Spread& point) {
  for (const auto& [axis, truth, sigma] :
       {std::tuple{&r.model.pan_axis, &s.truth.pan_axis, &r.pan}, std::tuple{&r.model.tilt_axis, &s.truth.tilt_axis, &r.tilt}}) {
    if (direction != nullptr) direction->add(direction_error_deg(*axis, *truth), sigma->direction_deg);
    point.add(point_error_mm(*axis, *truth), sigma->point_mm);
  }
}

/// The board's depth at rest, where most corners are.
double board_depth_m(const sim::Scenario& s) {
  return s.truth.camera_from_world(s.world_T_board.translation(), 0.0, 0.0).z();
}

/// The direction error about the axis' two perpendicular directions is what sigma_direction_deg
/// (the root of the trace of the direction's covariance) measures; the point error likewise.
TEST(Calibrate, RigidAndRefinedSigmasMatchTheSpreadOverSeedsAndBeatTheLinearFit) {
  constexpr int kSeeds = 40;
  struct Estimator {
    Method method;
    Spread direction, point;
    int gains_within_3_sigma = 0;
  };
  Estimator estimators[] = {{Method::rigid, {}, {}}, {Method::refined, {}, {}}};
  Spread linear_direction, linear_point;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const sim::Scenario s = sim::paper_scenario(std::uint64_t(1000 + seed));
    const Input input = input_from(s, sim::observe_sweep(s));
    for (Estimator& e : estimators) {
      Options options;
      options.method = e.method;
      const Result r = calibrate(input, options);
      add_axes(r, s, &e.direction, e.point);
      const auto within = [](double estimate, double truth, double sigma_pct) {
        return std::abs(estimate / truth - 1.0) * 100 <= 3 * sigma_pct;
      };
      e.gains_within_3_sigma += within(r.model.pan_servo.gain_rad_per_us(), s.truth.pan_servo.gain_rad_per_us(), r.pan.gain_pct);
      e.gains_within_3_sigma += within(r.model.tilt_servo.gain_rad_per_us(), s.truth.tilt_servo.gain_rad_per_us(), r.tilt.gain_pct);
    }
    Options linear_options;
    linear_options.method = Method::linear;
    const Result linear = calibrate(input, linear_options);
    linear_direction.add(direction_error_deg(linear.model.pan_axis, s.truth.pan_axis), 0);
    linear_direction.add(direction_error_deg(linear.model.tilt_axis, s.truth.tilt_axis), 0);
    linear_point.add(point_error_mm(linear.model.pan_axis, s.truth.pan_axis), 0);
    linear_point.add(point_error_mm(linear.model.tilt_axis, s.truth.tilt_axis), 0);
  }
  for (const Estimator& e : estimators) {
    SCOPED_TRACE(to_string(e.method));
    std::cout << to_string(e.method) << ": direction rms " << e.direction.rms() << " deg (reported "
              << e.direction.mean_reported() << "), point rms " << e.point.rms() << " mm (reported "
              << e.point.mean_reported() << "), gains within 3 sigma: " << e.gains_within_3_sigma << " of "
              << 2 * kSeeds << "\n";
    // 80 axis estimates: the RMS of the errors estimates the true spread to about 8 %; the
    // reported sigma must agree within 30 %.
    EXPECT_NEAR(e.direction.rms() / e.direction.mean_reported(), 1.0, 0.3);
    EXPECT_NEAR(e.point.rms() / e.point.mean_reported(), 1.0, 0.3);
    EXPECT_LT(e.direction.rms(), linear_direction.rms());
    EXPECT_LT(e.point.rms(), linear_point.rms());
    // 3 sigma holds 99.7 % of a normal spread: at most one miss in 80 is allowed for.
    EXPECT_GE(e.gains_within_3_sigma, 2 * kSeeds - 1);
  }
  std::cout << "linear: direction rms " << linear_direction.rms() << " deg, point rms " << linear_point.rms() << " mm\n";
}

// Bending servos over three board stations of the paper rig: the reported 1-sigma of each
// map's gain at rest and of its bend (where the fitted curve departs furthest from its
// tangent) against the spread of their errors over seeds.
TEST(Calibrate, BendingMapsGainAndBendSigmasMatchTheSpreadOverSeeds) {
  constexpr int kSeeds = 30;
  Spread gain, bend;
  int curves = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    sim::Scenario s = sim::paper_scenario(std::uint64_t(3000 + seed));
    s.stations = 3;
    const Input input = input_from(s, sim::observe_sweep(s));
    const Result r = calibrate(input);
    const ServoMap& fitted = r.model.pan_servo;
    const ServoMap& truth = s.truth.pan_servo;
    gain.add((fitted.gain_rad_per_us() / truth.gain_rad_per_us() - 1) * 100, r.pan.gain_pct);
    if (fitted.curve().empty()) continue;
    ++curves;
    const double at_us = fitted.bend_extreme().first;
    const auto off_tangent = [&](const ServoMap& m) { return m.angle_rad(at_us) - m.gain_rad_per_us() * (at_us - m.rest_us()); };
    bend.add(rad_to_deg(off_tangent(fitted) - off_tangent(truth)), r.pan.bend_sigma_deg);
  }
  std::cout << "pan gain at rest: rms error " << gain.rms() << " % (reported " << gain.mean_reported() << " %); bend: rms "
            << bend.rms() << " deg (reported " << bend.mean_reported() << " deg), curves chosen " << curves << " of "
            << kSeeds << "\n";
  EXPECT_EQ(curves, kSeeds);  // a 1.8 deg bow over +-58 deg of pan: always seen
  // 30 estimates: the RMS estimates the spread to about 13 %; within 30 % of the reported.
  EXPECT_NEAR(gain.rms() / gain.mean_reported(), 1.0, 0.3);
  EXPECT_NEAR(bend.rms() / bend.mean_reported(), 1.0, 0.3);
}

// The bundle fit on the wide webcam's pixels (0.05 px), its camera refined from the truth:
// the reported sigmas of the axes and of fx and cx match their spread over the seeds, and so
// does the projection uncertainty over the image (CameraUncertainty::projection, mrcal's
// measure): the RMS over seeds and the 33 x 19 grid of the projection difference against the
// true lens over the reported RMS.
TEST(Calibrate, BundleSigmasOfAxesAndIntrinsicsMatchTheSpreadOverSeeds) {
  constexpr int kSeeds = 40;
  Spread direction, point, fx, cx;
  Spread rigid_point, fixed_point;
  double bundle_pan_z_mm = 0.0;
  double rigid_pan_z_mm = 0.0;
  double pan_point_sigma_mm = 0.0;
  double projection_miss2 = 0.0, projection_reported2 = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const sim::Scenario s = sim::webcam_scenario(std::uint64_t(3000 + seed));
    const Input input = input_from(s, sim::observe_sweep(s));
    Options options;
    options.method = Method::bundle;
    options.intrinsics = Intrinsics::refine;
    const Result r = calibrate(input, options);
    ASSERT_TRUE(r.camera);
    add_axes(r, s, &direction, point);
    fx.add(r.model.camera.fx - s.truth.camera.fx, r.camera->fx_px);
    cx.add(r.model.camera.cx - s.truth.camera.cx, r.camera->cx_px);
    const PinholeCamera& truth = s.truth.camera;
    double miss2 = 0.0;
    for (int i = 0; i <= 32; ++i) {
      for (int j = 0; j <= 18; ++j) {
        const Eigen::Vector2d pixel(std::min(truth.width * i / 32.0, truth.width - 0.5), std::min(truth.height * j / 18.0, truth.height - 0.5));
        miss2 += (r.model.camera.project(truth.unproject(pixel, 1.0)) - pixel).squaredNorm() / (33 * 19);
      }
    }
    projection_miss2 += miss2 / kSeeds;
    projection_reported2 += r.camera->projection.rms_px * r.camera->projection.rms_px / kSeeds;
    Options held = options;
    held.intrinsics = Intrinsics::fixed;
    const Result fixed = calibrate(input, held);
    fixed_point.add(point_error_mm(fixed.model.pan_axis, s.truth.pan_axis), fixed.pan.point_mm);
    fixed_point.add(point_error_mm(fixed.model.tilt_axis, s.truth.tilt_axis), fixed.tilt.point_mm);
    const Result rigid = calibrate(input);
    rigid_point.add(point_error_mm(rigid.model.pan_axis, s.truth.pan_axis), rigid.pan.point_mm);
    rigid_point.add(point_error_mm(rigid.model.tilt_axis, s.truth.tilt_axis), rigid.tilt.point_mm);
    bundle_pan_z_mm += (r.model.pan_axis.point().z() - s.truth.pan_axis.point().z()) * 1e3 / kSeeds;
    rigid_pan_z_mm += (rigid.model.pan_axis.point().z() - s.truth.pan_axis.point().z()) * 1e3 / kSeeds;
    pan_point_sigma_mm += r.pan.point_mm / kSeeds;
  }
  std::cout << "bundle: direction rms " << direction.rms() << " deg (reported " << direction.mean_reported()
            << "), point rms " << point.rms() << " mm (reported " << point.mean_reported() << "), fx rms " << fx.rms()
            << " px (reported " << fx.mean_reported() << "), cx rms " << cx.rms() << " px (reported " << cx.mean_reported()
            << ")\nbundle, camera held at the truth: point rms " << fixed_point.rms() << " mm (reported "
            << fixed_point.mean_reported() << ")\nrigid (PnP corners): point rms " << rigid_point.rms() << " mm (reported " << rigid_point.mean_reported()
            << "); mean pan point z error: bundle " << bundle_pan_z_mm << " mm, rigid " << rigid_pan_z_mm
            << " mm (bundle's pan point sigma " << pan_point_sigma_mm << " mm)\n";
  const double projection_ratio = std::sqrt(projection_miss2 / projection_reported2);
  std::cout << "projection difference against the true lens " << std::sqrt(projection_miss2) << " px RMS, reported "
            << std::sqrt(projection_reported2) << " px: " << projection_ratio << "\n";
  EXPECT_NEAR(projection_ratio, 1.0, 0.3);
  // 80 axis estimates (40 for fx and cx: to about 11 %): the reported sigma within 30 %.
  EXPECT_NEAR(direction.rms() / direction.mean_reported(), 1.0, 0.3);
  EXPECT_NEAR(point.rms() / point.mean_reported(), 1.0, 0.3);
  EXPECT_NEAR(fx.rms() / fx.mean_reported(), 1.0, 0.3);
  EXPECT_NEAR(cx.rms() / cx.mean_reported(), 1.0, 0.3);
}

/// A forecast's projection RMS and axes' point and direction sigmas against those the fit it
/// forecast reports, over seeds: RMS ratios.
struct ForecastTally {
  double projection2 = 0.0, forecast_projection2 = 0.0, point2 = 0.0, forecast_point2 = 0.0;
  double direction2 = 0.0, forecast_direction2 = 0.0;
  int n = 0;
  template <typename Forecast>
  void add(const Result& with, const Forecast& forecast) {
    ASSERT_TRUE(with.camera);
    projection2 += std::pow(with.camera->projection.rms_px, 2);
    forecast_projection2 += std::pow(forecast.projection_rms_px, 2);
    point2 += std::pow(point_sigma_mm(with), 2);
    forecast_point2 += std::pow(forecast.point_mm, 2);
    direction2 += std::pow(direction_sigma_deg(with), 2);
    forecast_direction2 += std::pow(forecast.direction_deg, 2);
    ++n;
  }
  /// Prints the RMS figures and expects the three ratios within 30 % of 1.
  void expect_within_30_percent(const std::string& what) const {
    std::cout << what << " forecast over " << n << " webcams: projection " << std::sqrt(forecast_projection2 / n)
              << " px against " << std::sqrt(projection2 / n) << " reported by the fit that has them; points "
              << std::sqrt(forecast_point2 / n) << " mm against " << std::sqrt(point2 / n) << "; directions "
              << std::sqrt(forecast_direction2 / n) << " deg against " << std::sqrt(direction2 / n) << "\n";
    EXPECT_NEAR(std::sqrt(forecast_projection2 / projection2), 1.0, 0.3) << what;
    EXPECT_NEAR(std::sqrt(forecast_point2 / point2), 1.0, 0.3) << what;
    EXPECT_NEAR(std::sqrt(forecast_direction2 / direction2), 1.0, 0.3) << what;
  }
};

/// A random webcam's one-placement sweep, fitted by the bundle method with its camera refined.
struct OnePlacement {
  Options options;
  Input input;
  Result alone;
};

OnePlacement one_placement(const sim::Scenario& s) {
  OnePlacement one;
  one.options.method = Method::bundle;
  one.options.intrinsics = Intrinsics::refine;
  one.input = input_from(s, sim::observe_sweep(s));
  one.alone = calibrate(one.input, one.options);
  return one;
}

// Issue 33: a camera estimated from one board placement is told what further placements would
// do. The forecast (the fit's own camera, rig and noise swept again in simulation, with the
// standard placements and without) against the sigmas the fit with those placements reports,
// over random webcams with strong lenses: projection RMS and the axes' points and directions
// within 30 %. The first placement is at the distance a live session asks for
// (distance_placement_factor), as the true board at rest gives it to 0.05 (seeds 2 and 7: 0.55
// and 0.75; seed 7's forecast fell back to the turns alone before).
TEST(Calibrate, TheForecastOfFurtherPlacementsMatchesTheFitThatHasThem) {
  ForecastTally tally;
  int nearer_than_half = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    sim::Scenario s = sim::random_webcam_scenario(seed);
    const OnePlacement one = one_placement(s);
    const Input& input = one.input;
    const std::optional<PlacementForecast> forecast = pipeline::forecast_frames(input, one.alone, one.options).placements;
    ASSERT_TRUE(forecast) << seed;
    // The placements it names ("F:D,F:D,..."), swept on the true rig.
    std::vector<BoardPlacement> named;
    std::istringstream list(forecast->placements);
    for (std::string item; std::getline(list, item, ',');) {
      const std::size_t colon = item.find(':');
      named.push_back({std::stod(item.substr(0, colon)), std::stod(item.substr(colon + 1))});
    }
    ASSERT_EQ(forecast->count, int(named.size())) << seed;
    const std::vector<sim::FrameObservation> at_rest = sim::observe_sweep(s);
    std::vector<Eigen::Vector2d> rest_corners;
    for (const sim::CornerObservation& c : at_rest.front().corners) rest_corners.push_back(c.true_pixel);
    const double expected = distance_placement_factor(rest_corners, s.board.cols, s.truth.camera.width, s.truth.camera.height);
    if (named.size() == 3) {
      EXPECT_NEAR(named.front().distance_factor, expected, 0.051) << seed;
      nearer_than_half += expected > 0.5;
    }
    s.placements = named;
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    EXPECT_EQ(forecast->frames, int(sweep.size() - input.frames.size())) << seed;
    tally.add(calibrate(input_from(s, sweep), one.options), *forecast);
  }
  ASSERT_EQ(tally.n, 8);
  EXPECT_GT(nearer_than_half, 0) << "no seed's board is too large for half its distance: the rule is not exercised";
  tally.expect_within_30_percent("placement");
}

// Likewise for more diagonal poses at the one placement: the forecast (twice the sweep's diagonal
// poses, at least 8) against the sigmas the fit of that sweep reports, over random webcams
// with strong lenses: projection RMS and the axes' points and directions within 30 %.
TEST(Calibrate, TheForecastOfMoreDiagonalPosesMatchesTheFitThatHasThem) {
  ForecastTally tally;
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    sim::Scenario s = sim::random_webcam_scenario(seed);
    const OnePlacement one = one_placement(s);
    const std::optional<DiagonalForecast> forecast = pipeline::forecast_frames(one.input, one.alone, one.options).diagonals;
    ASSERT_TRUE(forecast) << seed;
    EXPECT_EQ(forecast->poses, std::max(8, 2 * s.mixed_frames)) << seed;
    s.mixed_frames = forecast->poses;
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    EXPECT_EQ(forecast->frames, int(sweep.size() - one.input.frames.size())) << seed;
    tally.add(calibrate(input_from(s, sweep), one.options), *forecast);
  }
  ASSERT_EQ(tally.n, 6);
  tally.expect_within_30_percent("diagonal");
}

// Corners located unequally well (each its own pixel covariance: sigmas of 0.05 to 0.6 px,
// stretched up to 3:1 in a random direction, as blur, obliquity and contrast make them), the
// pixels drawn from them: the bundle fit that weighs each corner by its covariance beats the
// one that gives all the same sigma (their RMS), and its sigmas still match its spread.
TEST(Calibrate, BundleFitWeighsEachCornerByItsPixelCovariance) {
  constexpr int kSeeds = 20;
  Spread weighed;
  Spread uniform;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const sim::Scenario s = sim::webcam_scenario(std::uint64_t(5000 + seed));
    Input input = input_from(s, sim::observe_sweep(s), /*noisy=*/false);
    sim::Rng rng = sim::stream(std::uint64_t(seed), 91);
    double variance_sum = 0.0;
    int corners = 0;
    for (Frame& f : input.frames) {
      for (CornerMeasurement& c : f.corners) {
        const double major = 0.05 * std::pow(12.0, sim::uniform(rng, 0.0, 1.0));
        const double minor = major * sim::uniform(rng, 1.0 / 3.0, 1.0);
        const Eigen::Matrix2d turn = Eigen::Rotation2Dd(sim::uniform(rng, 0.0, kPi)).toRotationMatrix();
        c.pixel_covariance_px2 = turn * Eigen::Vector2d(major * major, minor * minor).asDiagonal() * turn.transpose();
        c.pixel += turn * Eigen::Vector2d(sim::normal(rng, major), sim::normal(rng, minor));
        variance_sum += (major * major + minor * minor) / 2;
        ++corners;
      }
    }
    Options options;
    options.method = Method::bundle;
    const Result r = calibrate(input, options);
    for (Frame& f : input.frames) {
      for (CornerMeasurement& c : f.corners) c.pixel_covariance_px2.setZero();
    }
    input.noise.pixel_sigma_px = std::sqrt(variance_sum / corners);
    const Result same = calibrate(input, options);
    for (const auto& [result, spread] : {std::pair{&r, &weighed}, std::pair{&same, &uniform}}) {
      spread->add(point_error_mm(result->model.pan_axis, s.truth.pan_axis), result->pan.point_mm);
      spread->add(point_error_mm(result->model.tilt_axis, s.truth.tilt_axis), result->tilt.point_mm);
    }
  }
  std::cout << "axis points: weighed by each corner's covariance rms " << weighed.rms() << " mm (reported "
            << weighed.mean_reported() << "), one sigma for all " << uniform.rms() << " mm (reported "
            << uniform.mean_reported() << ")\n";
  EXPECT_LT(weighed.rms(), 0.8 * uniform.rms());
  // 40 axis estimates: a spread known to about 11 %.
  EXPECT_NEAR(weighed.rms() / weighed.mean_reported(), 1.0, 0.3);
}

TEST(Calibrate, RobustLossKeepsGrossOutliersAtBay) {
  // 5 % of the corners replaced by gross errors (10..50 cm off): the Cauchy loss keeps the
  // rigid fit within twice its clean error, and the outliers are counted.
  double clean_error = 0.0;
  double dirty_error = 0.0;
  int counted = 0;
  int planted = 0;
  for (int seed = 0; seed < 8; ++seed) {
    const sim::Scenario s = sim::paper_scenario(std::uint64_t(2000 + seed));
    const Input clean = input_from(s, sim::observe_sweep(s));
    Input dirty = clean;
    sim::Rng rng = sim::stream(std::uint64_t(seed), 77);
    for (Frame& f : dirty.frames) {
      if (f.pan_us == s.pan_nominal.rest_us() && f.tilt_us == s.tilt_nominal.rest_us()) continue;  // the world
      for (CornerMeasurement& c : f.corners) {
        if (sim::uniform(rng, 0, 1) < 0.05) {
          c.camera_m += Eigen::Vector3d(sim::uniform(rng, -1, 1), sim::uniform(rng, -1, 1), sim::uniform(rng, -1, 1))
                            .normalized() * sim::uniform(rng, 0.1, 0.5);
          ++planted;
        }
      }
    }
    const Result a = calibrate(clean);
    const Result b = calibrate(dirty);
    clean_error += point_error_mm(a.model.pan_axis, s.truth.pan_axis) + point_error_mm(a.model.tilt_axis, s.truth.tilt_axis);
    dirty_error += point_error_mm(b.model.pan_axis, s.truth.pan_axis) + point_error_mm(b.model.tilt_axis, s.truth.tilt_axis);
    counted += b.outlier_corners - a.outlier_corners;
  }
  std::cout << "point error: clean " << clean_error / 16 << " mm, with 5 % outliers " << dirty_error / 16 << " mm; "
            << counted << " of " << planted << " planted outliers counted\n";
  EXPECT_LT(dirty_error, 2 * clean_error);
  EXPECT_GE(counted, planted * 95 / 100);
}

// The learned noise model (--noise auto) on sensors whose depth noise follows each of four
// laws (Kinect v2's curve, a constant 2 mm, 0.6 z^2 mm, isotropic 1 mm): the spread of the
// rigid fit's axes over seeds matches its reported sigmas within 30 %, its errors are within
// 10 % of a fit given the sensor's true noise model, and the learned depth and lateral sigmas
// at the board are the law's within 15 %.
TEST(Calibrate, LearnedNoiseSigmasMatchTheSpreadOnFourDepthNoiseLaws) {
  constexpr int kSeeds = 30;
  for (const sim::DepthNoise law :
       {sim::DepthNoise::kinect_v2, sim::DepthNoise::constant, sim::DepthNoise::quadratic, sim::DepthNoise::isotropic}) {
    SCOPED_TRACE(sim::to_string(law));
    Spread direction, point, known_point;
    double depth_ratio = 0.0;
    double lateral_ratio = 0.0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      sim::Scenario s = sim::paper_scenario(std::uint64_t(4000 + seed));
      s.sensor.depth_noise_law = law;
      Input input = input_from(s, sim::observe_sweep(s));
      ASSERT_EQ(input.noise.kind, NoiseModel::Kind::learned);
      const Result r = calibrate(input);
      ASSERT_TRUE(r.learned_noise);
      add_axes(r, s, &direction, point);
      input.noise = pipeline::sensor_noise_model(s);
      Options known;
      known.learn_noise = false;
      const Result k = calibrate(input, known);
      add_axes(k, s, nullptr, known_point);
      const double z = board_depth_m(s);
      NoiseModel learned;
      learned.kind = NoiseModel::Kind::learned;
      learned.learned = r.learned_noise->components;
      learned.fx_px = s.truth.camera.fx;
      if (law == sim::DepthNoise::isotropic) {
        depth_ratio += learned.depth_sigma_m(z) / sim::kIsotropicCornerSigma_m / kSeeds;
        lateral_ratio += learned.lateral_sigma_m(z) / sim::kIsotropicCornerSigma_m / kSeeds;
      } else {
        depth_ratio += learned.depth_sigma_m(z) / sim::depth_sigma_m(law, z) / kSeeds;
        lateral_ratio += r.learned_noise->components.lateral_px / s.sensor.pixel_sigma_px / kSeeds;
      }
    }
    std::cout << sim::to_string(law) << ": direction rms " << direction.rms() << " deg (reported "
              << direction.mean_reported() << "), point rms " << point.rms() << " mm (reported " << point.mean_reported()
              << "), with the true noise model " << known_point.rms() << " mm; learned depth sigma " << depth_ratio
              << " and lateral " << lateral_ratio << " of the truth\n";
    // 60 axis estimates: the RMS of the errors estimates the spread to about 9 %.
    EXPECT_NEAR(direction.rms() / direction.mean_reported(), 1.0, 0.3);
    EXPECT_NEAR(point.rms() / point.mean_reported(), 1.0, 0.3);
    EXPECT_LT(point.rms(), 1.1 * known_point.rms());
    EXPECT_NEAR(depth_ratio, 1.0, 0.15);
    EXPECT_NEAR(lateral_ratio, 1.0, 0.15);
  }
}

// The bundle fit learns its own noise (--noise auto): a detector 3 times better than the
// --pixel-sigma it was given (0.03 px against 0.1) and depths that follow 0.6 z^2 mm, not the
// Kinect v2 curve the start assumes. Its learned pixel sigma and depth sigma at the board are
// the truth's within 15 %, the spread of its axes over seeds matches its reported sigmas
// within 30 %, and its errors are within 10 % of a bundle fit given the sensor's true noise.
// (Measured: 1.000 and 1.001 of the truth, the spread 1.16-1.20 of the sigmas, the errors 1.000
// of the true model's; Kinect's curve gave the same, bench_bundle part 3 has both.)
TEST(Calibrate, TheBundleFitLearnsItsPixelAndDepthNoise) {
  constexpr int kSeeds = 20;
  for (const sim::DepthNoise law : {sim::DepthNoise::quadratic}) {
    SCOPED_TRACE(sim::to_string(law));
    Spread direction, point, known_point;
    double pixel_ratio = 0.0;
    double depth_ratio = 0.0;
    for (int seed = 0; seed < kSeeds; ++seed) {
      sim::Scenario s = sim::paper_scenario(std::uint64_t(4100 + seed));
      s.sensor.depth_noise_law = law;
      s.sensor.pixel_sigma_px = 0.03;
      Input input = input_from(s, sim::observe_sweep(s));
      input.noise.pixel_sigma_px = 0.1;
      input.noise.learned.lateral_px = 0.1;
      Options options;
      options.method = Method::bundle;
      const Result r = calibrate(input, options);
      ASSERT_TRUE(r.learned_noise);
      add_axes(r, s, &direction, point);
      // The sensor's true noise, held (the given 0.1 px and Kinect v2's curve: 1.31 and 1.50
      // times the error, bench_bundle part 3).
      Options held = options;
      held.learn_noise = false;
      input.noise = pipeline::sensor_noise_model(s);
      const Result k = calibrate(input, held);
      add_axes(k, s, nullptr, known_point);
      const double z = board_depth_m(s);
      NoiseModel learned;
      learned.kind = NoiseModel::Kind::learned;
      learned.learned = r.learned_noise->components;
      pixel_ratio += r.learned_noise->components.lateral_px / s.sensor.pixel_sigma_px / kSeeds;
      depth_ratio += learned.depth_sigma_m(z) / sim::depth_sigma_m(law, z) / kSeeds;
    }
    std::cout << sim::to_string(law) << ": direction rms " << direction.rms() << " deg (reported "
              << direction.mean_reported() << "), point rms " << point.rms() << " mm (reported " << point.mean_reported()
              << "), with the true noise model " << known_point.rms() << " mm; learned pixel sigma " << pixel_ratio << " and depth " << depth_ratio << " of the truth\n";
    // 40 axis estimates: the RMS of the errors estimates the spread to about 11 %.
    EXPECT_NEAR(direction.rms() / direction.mean_reported(), 1.0, 0.3);
    EXPECT_NEAR(point.rms() / point.mean_reported(), 1.0, 0.3);
    EXPECT_LT(point.rms(), 1.1 * known_point.rms());
    EXPECT_NEAR(pixel_ratio, 1.0, 0.15);
    EXPECT_NEAR(depth_ratio, 1.0, 0.15);
  }
}

}  // namespace
}  // namespace pantilt::calib
