// A calibration that does not fit says so, and says why (issue 28), on the synthetic rigs' sweeps
// with their measured pixels and depths, the bundle fit with its noise learned (pt_calibrate's
// default for images): a focal length 5 % off, the lens' distortion left out, the board's squares
// 2 % and 10 % off in rig.yaml each end in a warning of the misfit and one naming the held
// quantity with the value the data give it (fx alone 10.5 % long too, where the rigid fit on
// the PnP corners does not converge; the servos' channels swapped); correct sweeps of every preset give no warning, and
// the held quantities' score tests are calibrated there (each beyond its 95 % quantile about 5 %
// of the time). Labelled slow: a bundle fit and a culprit search a case.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <optional>

#include "calib/sweep_input.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/sim/scenario.hpp"
#include "pantilt/vision/corners_3d.hpp"

namespace pantilt::calib {
namespace {

Result bundle_of(const Input& input) {
  Options options;
  options.method = Method::bundle;
  return calibrate(input, options);
}

/// The input as a user with a wrong rig.yaml or camera file would give it: `camera` in place of
/// the true one, the 3D corners of RGB-D frames unprojected with it (what the depth path does)
/// and those of RGB-only frames placed by PnP with it (what the images' path does).
Input with_camera(Input input, const PinholeCamera& camera, double pixel_sigma_px) {
  input.rig.camera = camera;
  for (Frame& f : input.frames) {
    if (!f.corners.empty() && !std::isfinite(f.corners[0].depth_m)) {
      std::vector<Eigen::Vector2d> pixels(std::size_t(input.rig.board.corner_count()));
      for (const CornerMeasurement& c : f.corners) pixels[std::size_t(input.rig.board.index(c.row, c.col))] = c.pixel;
      EXPECT_EQ(f.corners.size(), pixels.size()) << "frame " << f.frame << ": PnP needs the whole board";
      const std::optional<vision::Corners3d> pnp = vision::corners_from_pnp(pixels, input.rig.board, camera, pixel_sigma_px);
      EXPECT_TRUE(pnp) << "frame " << f.frame;
      if (!pnp) continue;
      for (CornerMeasurement& c : f.corners) {
        const std::size_t i = std::size_t(input.rig.board.index(c.row, c.col));
        c.camera_m = pnp->camera_m[i];
        c.covariance_m2 = pnp->covariance_m2[i];
      }
      continue;
    }
    for (CornerMeasurement& c : f.corners) {
      if (std::isfinite(c.depth_m)) c.camera_m = camera.unproject(c.pixel, c.depth_m);
    }
  }
  return input;
}

Input with_camera(const sim::Scenario& s, const PinholeCamera& camera) {
  return with_camera(input_from(s, sim::observe_sweep(s)), camera, std::max(s.sensor.pixel_sigma_px, 0.01));
}

/// The diagnostic naming a held quantity, or none.
const Diagnostic* named(const Result& r) {
  for (const Diagnostic& d : r.diagnostics) {
    if (d.code == Diagnostic::Code::held_quantity_off) return &d;
  }
  return nullptr;
}

bool has(const Result& r, Diagnostic::Code code) {
  for (const Diagnostic& d : r.diagnostics) {
    if (d.code == code) return true;
  }
  return false;
}

TEST(Diagnosis, AFocalLengthFivePercentLongIsNamedWithTheDataValue) {
  for (const sim::Scenario& s : {sim::paper_scenario(4), sim::random_scenario(12), sim::desk_scenario(3)}) {
    SCOPED_TRACE(s.name + " seed " + std::to_string(s.seed));
    PinholeCamera wrong = s.truth.camera;
    wrong.fx *= 1.05;
    wrong.fy *= 1.05;
    const Result r = bundle_of(with_camera(s, wrong));
    // With depth the pixels cannot follow a wrong focal length: far beyond the images' noise.
    // Without, the servo gains and the board's distance take up most of it, and the focal
    // length's own test tells (it would take up three quarters of what is left).
    if (s.sensor.has_depth) {
      EXPECT_TRUE(has(r, Diagnostic::Code::noise_beyond_images));
    }
    const Diagnostic* d = named(r);
    ASSERT_NE(d, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
    EXPECT_EQ(d->quantity, HeldQuantity::focal_length) << describe(*d);
    EXPECT_NEAR(d->suggested[0] / s.truth.camera.fx, 1.0, 0.01) << describe(*d);
  }
}

// fx alone 10.5 % long on an RGB-only rig (a rig.yaml's fx mistyped, fy right): the PnP corners
// the rigid fit is given are so far off that it does not converge; it is only the bundle fit's
// start, so the bundle fit goes on and names the focal length, fx from the data within 1 %, and
// that it is fx, instead of stopping with "the rigid fit did not converge".
TEST(Diagnosis, AFocalLengthTenPercentLongAloneIsNamedNotAFailedFit) {
  for (const sim::Scenario& s : {sim::desk_scenario(3), sim::webcam_scenario(2)}) {
    SCOPED_TRACE(s.name + " seed " + std::to_string(s.seed));
    PinholeCamera wrong = s.truth.camera;
    wrong.fx *= 1.105;
    const Result r = bundle_of(with_camera(s, wrong));
    const Diagnostic* d = named(r);
    ASSERT_NE(d, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
    EXPECT_EQ(d->quantity, HeldQuantity::focal_length) << describe(*d);
    EXPECT_NEAR(d->suggested[0] / s.truth.camera.fx, 1.0, 0.01) << describe(*d);
    EXPECT_NEAR(d->suggested[1] / s.truth.camera.fy, 1.0, 0.01) << describe(*d);
    EXPECT_NE(describe(*d).find(" % long (fx; fy about as the data give it): the data give fx"), std::string::npos)
        << describe(*d);
  }
}

// The servos' channels swapped on a rig with diagonal poses (the webcam's 8): the bundle fit
// runs (its diagonal poses' corners all far off the model left the held quantities' trimmed
// test without a row for their angles: "an angle is not determined" before), the crossed axes
// are told with the diagonal poses that test the chain, and those poses' moves are off the map.
TEST(Diagnosis, SwappedChannelsWithDiagonalPosesAreToldNotAFailedCovariance) {
  const sim::Scenario s = sim::webcam_scenario(2);
  const Result r = bundle_of(with_channels_swapped(input_from(s, sim::observe_sweep(s))));
  const Diagnostic* crossed = nullptr;
  for (const Diagnostic& d : r.diagnostics) {
    if (d.code == Diagnostic::Code::axes_crossed) crossed = &d;
  }
  ASSERT_NE(crossed, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
  EXPECT_EQ(crossed->count, s.mixed_frames);
  EXPECT_NE(describe(*crossed).find("which the diagonal poses test"), std::string::npos) << describe(*crossed);
  EXPECT_TRUE(has(r, Diagnostic::Code::move_off_map) || has(r, Diagnostic::Code::misfit_frames)) << r.warnings.size();
}

TEST(Diagnosis, DistortionLeftOutIsNamedWithTheDataValue) {
  for (const sim::Scenario& s : {sim::desk_scenario(4), sim::desk_scenario(9), sim::webcam_scenario(2)}) {
    SCOPED_TRACE(s.name + " seed " + std::to_string(s.seed));
    PinholeCamera wrong = s.truth.camera;
    wrong.distortion = {0, 0, 0, 0, 0};
    const Result r = bundle_of(with_camera(s, wrong));
    const Diagnostic* d = named(r);
    ASSERT_NE(d, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
    EXPECT_EQ(d->quantity, HeldQuantity::radial_distortion) << describe(*d);
    // k1 from the data within a fifth of the true lens' (k2 trades with k1 over the image).
    EXPECT_NEAR(d->suggested[0] / s.truth.camera.distortion[0], 1.0, 0.2) << describe(*d);
  }
}

TEST(Diagnosis, ASquareSizeOffInRigYamlIsNamedOnRgbd) {
  for (const double factor : {0.98, 0.90}) {
    for (const sim::Scenario& s : {sim::paper_scenario(4), sim::random_scenario(13)}) {
      SCOPED_TRACE(s.name + " seed " + std::to_string(s.seed) + " square x" + std::to_string(factor));
      Input input = input_from(s, sim::observe_sweep(s));
      input.rig.board.square_m *= factor;
      const Result r = bundle_of(input);
      const Diagnostic* d = named(r);
      ASSERT_NE(d, nullptr) << (r.warnings.empty() ? "no warning" : r.warnings[0]);
      EXPECT_EQ(d->quantity, HeldQuantity::square_size) << describe(*d);
      EXPECT_NEAR(d->suggested[0] / s.board.square_m, 1.0, 0.005) << describe(*d);
      EXPECT_NE(d->detail.find("the depth images measure them at"), std::string::npos) << describe(*d);
    }
  }
}

// A servo whose moves turn from 10 us beside its rest pulse (the rest frame taken before the
// servo settled; here every other frame's pulse written 10 us high): the rest pulse is named,
// that servo's alone, with the shift the moves give it, by the rigid fit on the 3D corners and
// by the default bundle fit: the shift between half and 1.2 times the truth. (The pan's comes
// out 6.5 to 7.3 us: where a sweep runs one way and back the backlash and a curve take part of
// it; the tilt's 10.4.)
TEST(Diagnosis, AServoTurningFromBesideItsRestPulseIsNamed) {
  for (const sim::Scenario& s : {sim::paper_scenario(4), sim::random_scenario(3), sim::webcam_scenario(2)}) {
    for (const Servo servo : {Servo::pan, Servo::tilt}) {
      SCOPED_TRACE(s.name + " seed " + std::to_string(s.seed) + " " + to_string(servo));
      Input input = input_from(s, sim::observe_sweep(s));
      const double rest_us = servo == Servo::pan ? input.rig.pan_servo.rest_us() : input.rig.tilt_servo.rest_us();
      for (Frame& f : input.frames) {
        double& pulse = servo == Servo::pan ? f.pan_us : f.tilt_us;
        if (pulse != rest_us) pulse += 10.0;
      }
      for (const Method method : {Method::rigid, Method::bundle}) {
        if (method == Method::rigid && !s.sensor.has_depth) continue;
        Options options;
        options.method = method;
        const Result r = calibrate(input, options);
        const Diagnostic* d = nullptr;
        for (const Diagnostic& found : r.diagnostics) {
          if (found.code == Diagnostic::Code::held_quantity_off && found.quantity == HeldQuantity::rest_pulse) d = &found;
        }
        ASSERT_NE(d, nullptr) << to_string(method) << ": " << (r.warnings.empty() ? "no warning" : r.warnings[0]);
        EXPECT_EQ(d->servo, servo) << describe(*d);
        EXPECT_GT(d->suggested[0] - rest_us, 5.0) << describe(*d);
        EXPECT_LT(d->suggested[0] - rest_us, 12.0) << describe(*d);
      }
    }
  }
}

// Correct sweeps of every preset: no warning at all; and the score tests of the held quantities
// (reported, not warned of: a culprit is only named for a misfit, by refitting) are calibrated:
// beyond their 95 % quantile within a factor of two of one time in twenty, their statistic's
// mean within 30 % of its degrees of freedom (the mean of n tests' chi-square over its dof has
// a sigma of about sqrt(2 / (dof n)), 0.08 here).
TEST(Diagnosis, CorrectSweepsGiveNoWarningAndTheScoreTestsAreCalibrated) {
  int tests = 0;
  int beyond = 0;
  double statistic = 0.0;
  int dof = 0;
  std::map<HeldQuantity, std::pair<double, int>> by_quantity;  // statistic / dof, tests
  for (const char* preset : {"paper", "desk", "webcam", "random"}) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      const sim::Scenario s = sim::scenario_by_name(preset, 100 + seed);
      const Result r = bundle_of(input_from(s, sim::observe_sweep(s)));
      EXPECT_TRUE(r.warnings.empty()) << preset << " seed " << 100 + seed << ": " << r.warnings[0];
      for (const HeldTest& t : r.held_tests) {
        ++by_quantity[t.quantity].second;
        by_quantity[t.quantity].first += t.statistic / t.dof;
        // The rest pulse's test runs hot by design (servo_map_fit.hpp: a servo's deadband puts its
        // map a fraction of a microsecond off rest, which a precise sweep sees); the camera's
        // and the board's are the culprit's.
        if (t.quantity == HeldQuantity::rest_pulse) continue;
        const double quantile = t.dof == 1 ? 3.841 : t.dof == 2 ? 5.991 : 7.815;
        ++tests;
        beyond += t.statistic > quantile;
        statistic += t.statistic;
        dof += t.dof;
      }
    }
  }
  const double rate = double(beyond) / tests;
  std::cout << "score tests beyond their 95 % quantile on correct sweeps: " << beyond << " of " << tests
            << "; statistic over dof " << statistic / dof << "\n";
  for (const auto& [quantity, sum] : by_quantity) {
    std::cout << "  " << to_string(quantity) << ": mean statistic over dof " << sum.first / sum.second << " ("
              << sum.second << " tests)\n";
  }
  EXPECT_GE(rate, 0.025);
  EXPECT_LE(rate, 0.10);
  EXPECT_NEAR(statistic / dof, 1.0, 0.3);
}

}  // namespace
}  // namespace pantilt::calib
