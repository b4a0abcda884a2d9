// The calibration file: exact round trip, atomic writing, and a message naming file, line and
// key for each malformed case.
#include "pantilt/io/calibration_file.hpp"

#include <gtest/gtest.h>

#include <tuple>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/sim/presets.hpp"
#include "support/eigen_near.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::io {
namespace {

std::string paper_text() { return format_calibration(Calibration{sim::paper_model()}); }

TEST(CalibrationFile, RoundTripIsExact) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const PanTiltModel model = sim::random_model(seed);
    const PanTiltModel read = parse_calibration(format_calibration({model}), "test.yaml").model;
    // The axes to the last bit: the reader keeps a direction and point that are canonical to
    // rounding as written, so reading and writing again changes no digit.
    EXPECT_TRUE(read.pan_axis.direction() == model.pan_axis.direction()) << "seed " << seed;
    EXPECT_TRUE(read.pan_axis.point() == model.pan_axis.point()) << "seed " << seed;
    EXPECT_TRUE(read.tilt_axis.direction() == model.tilt_axis.direction()) << "seed " << seed;
    EXPECT_TRUE(read.tilt_axis.point() == model.tilt_axis.point()) << "seed " << seed;
    EXPECT_EQ(format_calibration({read}), format_calibration({model})) << "seed " << seed;
    EXPECT_EQ(read.pan_servo.rest_us(), model.pan_servo.rest_us());
    EXPECT_EQ(read.pan_servo.gain_rad_per_us(), model.pan_servo.gain_rad_per_us());
    EXPECT_EQ(read.tilt_servo.min_us(), model.tilt_servo.min_us());
    EXPECT_EQ(read.tilt_servo.max_us(), model.tilt_servo.max_us());
    EXPECT_EQ(read.camera.width, model.camera.width);
    EXPECT_EQ(read.camera.fx, model.camera.fx);
    EXPECT_EQ(read.camera.cy, model.camera.cy);
    EXPECT_EQ(read.camera.distortion, model.camera.distortion);
  }
}

// Where the intrinsics came from, and a refining calibration's 1-sigma of them, round-trip;
// files without them (older ones, or the model alone) still read.
TEST(CalibrationFile, TheCameraSourceAndItsSigmasRoundTrip) {
  Calibration calibration{sim::paper_model()};
  calibration.camera =
      CameraEstimate{"refined", std::array<double, 9>{0.25, 0.24, 0.09, 0.16, 6.7e-5, 4e-5, 1e-6, 2e-6, 0}, 0.31, 0.87, std::nullopt};
  // The intrinsics' covariance (issue 33): a random symmetric positive one, k3 held.
  Eigen::Matrix<double, 9, 9> root = Eigen::Matrix<double, 9, 9>::Random();
  root.row(8).setZero();
  const Eigen::Matrix<double, 9, 9> covariance = root * root.transpose() * 1e-3;
  calibration.camera->covariance = covariance;
  calibration.fit = FitSummary{"bundle", "d", "2026-12-15T00:00:00Z", "t", 32, 1728, 0, 0, 0.28, 0.037, "rgbd", std::nullopt};
  const Calibration read = parse_calibration(format_calibration(calibration), "test.yaml");
  ASSERT_TRUE(read.camera && read.camera->sigma);
  EXPECT_EQ(read.camera->source, "refined");
  EXPECT_EQ(*read.camera->sigma, *calibration.camera->sigma);
  EXPECT_EQ(read.camera->sigma_projection_rms_px, 0.31);
  EXPECT_EQ(read.camera->sigma_projection_max_px, 0.87);
  ASSERT_TRUE(read.camera->covariance);
  EXPECT_EQ(*read.camera->covariance, covariance);  // to the last bit (shortest round-trip decimals)
  // Not a covariance: refused, naming the key.
  for (const auto& [entry, value, expected] :
       {std::tuple{0, -1.0, "its diagonal entry 1 is below 0"}, std::tuple{1, 5.0, "rows 1 and 2 are not those of a covariance"}}) {
    Calibration broken = calibration;
    (*broken.camera->covariance)(0, entry) = value;
    try {
      parse_calibration(format_calibration(broken), "test.yaml");
      FAIL() << "accepted " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("camera.covariance")), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
  ASSERT_TRUE(read.fit && read.fit->rms_residual_px);
  EXPECT_EQ(*read.fit->rms_residual_px, 0.037);
  calibration.camera = CameraEstimate{};  // given
  const Calibration given = parse_calibration(format_calibration(calibration), "test.yaml");
  ASSERT_TRUE(given.camera);
  EXPECT_EQ(given.camera->source, "given");
  EXPECT_FALSE(given.camera->sigma);
  EXPECT_FALSE(parse_calibration(paper_text(), "test.yaml").camera);
  std::string bad = format_calibration(calibration);
  bad.replace(bad.find("source: given"), 13, "source: guessed");
  try {
    parse_calibration(bad, "test.yaml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera.source: 'guessed': it is given, refined, estimated or nominal"), std::string::npos) << e.what();
  }
}

// The noise model a fit used, and a learned one's components with their sigmas, round-trip
// exactly; a file without them reads.
TEST(CalibrationFile, TheLearnedNoiseModelRoundTrips) {
  Calibration calibration{sim::paper_model()};
  calibration.fit = FitSummary{"rigid", "d", "2026-12-16T00:00:00Z", "t", 39, 2730, 0, 0, 1.7, std::nullopt, "learned",
                               LearnedNoise{0.1013, 0.0021, 0.0, 0.013, 1.52, 0.031, 0.297, 0.0112, 2}};
  const Calibration read = parse_calibration(format_calibration(calibration), "test.yaml");
  ASSERT_TRUE(read.fit && read.fit->learned_noise);
  EXPECT_EQ(read.fit->noise, "learned");
  const LearnedNoise& a = *calibration.fit->learned_noise;
  const LearnedNoise& b = *read.fit->learned_noise;
  EXPECT_EQ(std::tie(a.lateral_px, a.sigma_lateral_px, a.lateral_mm, a.sigma_lateral_mm, a.depth_mm, a.sigma_depth_mm,
                     a.depth_mm_per_m2, a.sigma_depth_mm_per_m2, a.fits),
            std::tie(b.lateral_px, b.sigma_lateral_px, b.lateral_mm, b.sigma_lateral_mm, b.depth_mm, b.sigma_depth_mm,
                     b.depth_mm_per_m2, b.sigma_depth_mm_per_m2, b.fits));
  calibration.fit->noise.clear();
  calibration.fit->learned_noise.reset();
  const Calibration older = parse_calibration(format_calibration(calibration), "test.yaml");
  ASSERT_TRUE(older.fit);
  EXPECT_EQ(older.fit->noise, "");
  EXPECT_FALSE(older.fit->learned_noise);
}

TEST(CalibrationFile, BacklashRoundTripsAndIsOptional) {
  PanTiltModel model = sim::paper_model();
  const ServoMap& pan = model.pan_servo;
  model.pan_servo = ServoMap(pan.rest_us(), pan.gain_rad_per_us(), pan.min_us(), pan.max_us(), 2.75);
  const std::string text = format_calibration({model});
  EXPECT_NE(text.find("  backlash_us: 2.75\n"), std::string::npos);
  const PanTiltModel read = parse_calibration(text, "test.yaml").model;
  EXPECT_EQ(read.pan_servo.backlash_us(), 2.75);
  EXPECT_EQ(read.tilt_servo.backlash_us(), 0.0);  // absent: none
}

// The pulses each servo was calibrated over: written when known, read back exactly, optional
// (older files and nominal maps have none); a range that falls is refused naming the field.
TEST(CalibrationFile, TheCalibratedPulseRangeRoundTripsAndIsOptional) {
  PanTiltModel model = sim::paper_model();
  model.pan_servo = model.pan_servo.with_calibrated_range(863.5, 2153);
  const std::string text = format_calibration({model});
  EXPECT_NE(text.find("  calibrated_us: [863.5, 2153]\n"), std::string::npos) << text;
  const PanTiltModel read = parse_calibration(text, "test.yaml").model;
  EXPECT_EQ(read.pan_servo.calibrated_low_us(), 863.5);
  EXPECT_EQ(read.pan_servo.calibrated_high_us(), 2153.0);
  EXPECT_TRUE(std::isnan(read.tilt_servo.calibrated_low_us()));
  EXPECT_TRUE(read.tilt_servo.pulse_calibrated(2400.0));  // unknown: no warning
  std::string bad = text;
  bad.replace(bad.find("[863.5, 2153]"), 13, "[2153, 863.5]");
  try {
    parse_calibration(bad, "test.yaml");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("test.yaml:\\d+: pan.calibrated_us: 2153..863.5 must rise"))) << e.what();
  }
}

// A bending map: the curve and its bend with 1-sigma are written to the last digit and read
// back to the same map; a curve without its range, or one that turns back, is refused naming
// the field.
TEST(CalibrationFile, AServoCurveRoundTripsExactlyAndABadOneIsRefused) {
  Calibration calibration{sim::paper_model()};
  ServoCurve curve;
  curve.scale_us = 612.5;
  curve.coefficients_rad = {0.0123456789012345, -0.00711, 0.0031};
  calibration.model.pan_servo =
      calibration.model.pan_servo.with_calibrated_range(863.5, 2153).with_curve(curve).with_beyond_slopes(0.0015, 0.00162);
  calibration.pan = JointEstimate{0.01, 0.2, 0.3, 0.734, 0.021, 0.034};
  const std::string text = format_calibration(calibration);
  EXPECT_NE(text.find("  curve:\n    scale_us: 612.5\n    coefficients_rad: [0.0123456789012345, -0.00711, 0.0031]\n"
                      "    beyond_slopes_rad_per_us: [0.0015, 0.00162]\n"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("  bend_deg: 0.734\n  sigma_bend_deg: 0.021\n"), std::string::npos) << text;
  const Calibration read = parse_calibration(text, "test.yaml");
  EXPECT_EQ(read.model.pan_servo.curve().coefficients_rad, curve.coefficients_rad);
  EXPECT_EQ(read.model.pan_servo.curve().scale_us, 612.5);
  for (double pulse = 500; pulse <= 2500; pulse += 50) {
    EXPECT_EQ(read.model.pan_servo.angle_rad(pulse), calibration.model.pan_servo.angle_rad(pulse));
  }
  // A file from before the slopes beyond were written: the curve's end slopes.
  std::string older = text;
  older.erase(older.find("    beyond_slopes_rad_per_us"), std::string("    beyond_slopes_rad_per_us: [0.0015, 0.00162]\n").size());
  EXPECT_EQ(parse_calibration(older, "test.yaml").model.pan_servo.slope_rad_per_us(2400),
            calibration.model.pan_servo.with_curve(curve).slope_rad_per_us(2153));
  EXPECT_EQ(read.pan->bend_deg, 0.734);
  EXPECT_EQ(read.pan->sigma_bend_deg, 0.021);
  EXPECT_EQ(read.pan->sigma_settle_deg, 0.034);
  const std::optional<ModelUncertainty> u = model_uncertainty(read);
  ASSERT_TRUE(u.has_value());
  EXPECT_NEAR(u->pan.settle_rad, deg_to_rad(0.034), 1e-15);
  EXPECT_NEAR(u->pan.gain_rel, 0.003, 1e-15);
  EXPECT_NEAR(u->pan.point_m, 0.0002, 1e-15);
  EXPECT_EQ(u->tilt.settle_rad, 0.0);  // the file has no tilt estimate
  EXPECT_FALSE(model_uncertainty(Calibration{sim::paper_model()}).has_value());
  // A sigma below 0 (a sign typed by mistake) is refused, naming the key; a bend is signed.
  std::string negative = text;
  negative.replace(negative.find("sigma_settle_deg: 0.034"), 23, "sigma_settle_deg: -0.034");
  try {
    parse_calibration(negative, "test.yaml");
    ADD_FAILURE() << "a negative sigma was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("test.yaml:\\d+: pan.sigma_settle_deg: is -0.034; .*not negative")))
        << e.what();
  }
  // The sweep's own bends: written with their sigmas, read into the model's uncertainty (a
  // bend signed, a sigma below 0 refused); absent (older files) they count as 0.
  EXPECT_EQ(text.find("sweep_"), std::string::npos) << text;
  EXPECT_EQ(u->pan.sweep.s_bend_sigma_rad, 0.0);
  Calibration bends = calibration;
  bends.pan->sweep_bow_deg = -0.031;
  bends.pan->sigma_sweep_bow_deg = 0.012;
  bends.pan->sweep_s_bend_deg = 0.094;
  bends.pan->sigma_sweep_s_bend_deg = 0.02;
  const std::string bends_text = format_calibration(bends);
  EXPECT_NE(bends_text.find("  sigma_settle_deg: 0.034\n  sweep_bow_deg: -0.031\n  sigma_sweep_bow_deg: 0.012\n"
                            "  sweep_s_bend_deg: 0.094\n  sigma_sweep_s_bend_deg: 0.02\n"),
            std::string::npos)
      << bends_text;
  const SweepBends read_bends = model_uncertainty(parse_calibration(bends_text, "test.yaml"))->pan.sweep;
  EXPECT_NEAR(read_bends.bow_rad, deg_to_rad(-0.031), 1e-15);
  EXPECT_NEAR(read_bends.bow_sigma_rad, deg_to_rad(0.012), 1e-15);
  EXPECT_NEAR(read_bends.s_bend_rad, deg_to_rad(0.094), 1e-15);
  EXPECT_NEAR(read_bends.s_bend_sigma_rad, deg_to_rad(0.02), 1e-15);
  std::string negative_bend_sigma = bends_text;
  negative_bend_sigma.replace(negative_bend_sigma.find("sigma_sweep_s_bend_deg: 0.02"), 28, "sigma_sweep_s_bend_deg: -0.02");
  try {
    parse_calibration(negative_bend_sigma, "test.yaml");
    ADD_FAILURE() << "a negative sigma was accepted";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("test.yaml:\\d+: pan.sigma_sweep_s_bend_deg: is -0.02; .*not negative")))
        << e.what();
  }
  std::string bent_down = text;
  bent_down.replace(bent_down.find("bend_deg: 0.734"), 15, "bend_deg: -0.734");
  EXPECT_EQ(parse_calibration(bent_down, "test.yaml").pan->bend_deg, -0.734);
  EXPECT_TRUE(read.model.tilt_servo.curve().empty());
  const auto refused = [&](const std::string& from, const std::string& to, const std::string& message) {
    std::string bad = text;
    bad.replace(bad.find(from), from.size(), to);
    try {
      parse_calibration(bad, "test.yaml");
      ADD_FAILURE() << "accepted: " << to;
    } catch (const InputError& e) {
      EXPECT_TRUE(std::regex_search(e.what(), std::regex(message))) << e.what();
    }
  };
  refused("  calibrated_us: [863.5, 2153]\n", "", "test.yaml:\\d+: pan.curve: .*needs the calibrated range");
  refused("[0.0123456789012345, -0.00711, 0.0031]", "[0.0123456789012345, -0.9, 0.0031]",
          "test.yaml:\\d+: pan.curve: .*must rise over its whole calibrated range");
  refused("scale_us: 612.5", "scale_us: -1", "test.yaml:\\d+: pan.curve.scale_us");
  refused("[0.0123456789012345, -0.00711, 0.0031]", "[]", "test.yaml:\\d+: pan.curve.coefficients_rad: must be a list");
  refused("[0.0123456789012345, -0.00711, 0.0031]", "[0.01, x]", "test.yaml:\\d+: pan.curve.coefficients_rad");
  refused("[0.0015, 0.00162]", "[0.0015, -0.001]", "test.yaml:\\d+: pan.curve.beyond_slopes_rad_per_us: must be two positive");
  refused("[0.0015, 0.00162]", "[0.0015]", "test.yaml:\\d+: pan.curve.beyond_slopes_rad_per_us");
}

TEST(CalibrationFile, WritesAtomicallyAndReadsBack) {
  const testing::TempDir dir;
  const std::filesystem::path path = dir.path() / "calib.yaml";
  write_calibration(path, {sim::paper_model()});
  const PanTiltModel read = read_calibration(path).model;
  EXPECT_EIGEN_NEAR(read.pan_axis.direction(), sim::paper_model().pan_axis.direction(), 1e-16);
  // No temporary file is left beside it.
  int files = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

TEST(CalibrationFile, FailedWriteLeavesTheOldFileAlone) {
  const testing::TempDir dir;
  const std::filesystem::path missing_dir = dir.path() / "no" / "such" / "calib.yaml";
  EXPECT_THROW(write_calibration(missing_dir, {sim::paper_model()}), FileError);
  EXPECT_FALSE(std::filesystem::exists(missing_dir));
}

// A device, a pipe or a directory is not read (/dev/zero would be read until memory ran out);
// a file over the size cap is refused saying the cap.
TEST(CalibrationFile, OnlyARegularFileOfSaneSizeIsRead) {
  for (const char* path : {"/dev/zero", "/tmp"}) {
    try {
      read_calibration(path);
      ADD_FAILURE() << path << " read";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string(path) + ": is"), std::string::npos) << e.what();
    }
  }
  testing::TempDir dir;
  std::ofstream(dir.path() / "big.yaml") << paper_text() << std::string(2 << 20, '#');
  try {
    read_calibration(dir.path() / "big.yaml");
    ADD_FAILURE() << "a 2 MB calibration file read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes; a calibration or rig file is at most 1048576 bytes"), std::string::npos)
        << e.what();
  }
}

TEST(CalibrationFile, MissingFileNamesIt) {
  try {
    read_calibration("/nonexistent/calib.yaml");
    FAIL() << "no error";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/calib.yaml"), std::string::npos);
  }
}

/// `paper_text()` with the first match of `pattern` replaced, parsed: the message it gives.
std::string error_after(const std::string& pattern, const std::string& replacement) {
  const std::string text = std::regex_replace(paper_text(), std::regex(pattern), replacement,
                                              std::regex_constants::format_first_only);
  EXPECT_NE(text, paper_text()) << "pattern " << pattern << " did not match";
  try {
    parse_calibration(text, "calib.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

struct Malformed {
  const char* name;
  const char* pattern;
  const char* replacement;
  const char* expected;  // a regex the message must contain
};

class CalibrationFileMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(CalibrationFileMalformed, IsRejectedWithFileLineAndKey) {
  const Malformed& m = GetParam();
  const std::string message = error_after(m.pattern, m.replacement);
  EXPECT_TRUE(std::regex_search(message, std::regex(m.expected))) << message;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CalibrationFileMalformed,
    ::testing::Values(
        Malformed{"unknown_format", "pantilt-calibration/1", "pantilt-calibration/9",
                  "calib.yaml:\\d+: format: is 'pantilt-calibration/9'"},
        Malformed{"missing_key", "  gain_rad_per_us: [^\\n]*\\n", "", "calib.yaml:\\d+: pan: missing key 'gain_rad_per_us'"},
        Malformed{"wrong_type", "rest_us: 1500", "rest_us: fifteen", "calib.yaml:\\d+: pan.rest_us: must be a number, got 'fifteen'"},
        Malformed{"nan", "rest_us: 1500", "rest_us: .nan", "calib.yaml:\\d+: pan.rest_us: must be a finite number"},
        Malformed{"inf", "fx: 1081.37", "fx: .inf", "calib.yaml:\\d+: camera.fx: must be a finite number"},
        Malformed{"list_size", "direction: \\[([^,\\]]+), ([^,\\]]+), ([^\\]]+)\\]", "direction: [$1, $2]",
                  "calib.yaml:\\d+: pan.direction: must be a list of 3 numbers"},
        Malformed{"not_unit", "direction: \\[([^,\\]]+), ([^,\\]]+), ([^\\]]+)\\]", "direction: [0.5, 0.5, 0.5]",
                  "calib.yaml:\\d+: pan.direction: has length 0.866\\d*; it must be a unit vector"},
        Malformed{"min_above_max", "min_us: 500", "min_us: 2600", "calib.yaml:\\d+: pan.min_us: 2600 must be below max_us 2500"},
        Malformed{"rest_outside", "rest_us: 1500", "rest_us: 2600", "calib.yaml:\\d+: pan.rest_us: 2600 is outside the limits"},
        Malformed{"zero_gain", "gain_rad_per_us: [^\\n]*", "gain_rad_per_us: 0", "calib.yaml:\\d+: pan.gain_rad_per_us: is 0; it must be positive"},
        Malformed{"negative_backlash", "max_us: 2500", "max_us: 2500\n  backlash_us: -1",
                  "calib.yaml:\\d+: pan.backlash_us: -1 must be at least 0"},
        Malformed{"bad_width", "width: 1920", "width: -3", "calib.yaml:\\d+: camera.width: must be a positive whole number"},
        Malformed{"missing_section", "\ntilt:", "\ntilted:", "calib.yaml:\\d+: missing key 'tilt'"},
        Malformed{"not_yaml", "format:", "format: [", "calib.yaml:\\d+: not valid YAML"},
        // A key twice: YAML would quietly take the first; both lines are named.
        Malformed{"duplicate_key", "rest_us: 1500", "rest_us: 1500\n  rest_us: 2000",
                  "calib.yaml:(\\d+): pan.rest_us: appears twice \\(also on line \\d+\\)"},
        Malformed{"duplicate_format", "format: pantilt-calibration/1", "format: pantilt-calibration/1\nformat: other",
                  "calib.yaml:\\d+: format: appears twice"},
        // Values no rig can have.
        Malformed{"huge_gain", "gain_rad_per_us: [^\\n]*", "gain_rad_per_us: 1e308",
                  "calib.yaml:\\d+: pan.gain_rad_per_us: is 1e\\+?308; it must lie within 0..0.01 \\(rad/us"},
        Malformed{"huge_fx", "fx: 1081.37", "fx: 1e308", "calib.yaml:\\d+: camera.fx: is 1e\\+?308; it must lie within"},
        Malformed{"huge_limits", "min_us: 500", "min_us: -100000",
                  "calib.yaml:\\d+: pan.min_us: is -100000; it must lie within 0..5000"},
        Malformed{"far_axis", "point_m: \\[[^\\]]*\\]", "point_m: [0, 1e6, 0]",
                  "calib.yaml:\\d+: pan.point_m: is 1000000.0* m from the camera; a rig's axis passes within 10 m"},
        Malformed{"huge_image", "width: 1920", "width: 30000", "calib.yaml:\\d+: camera.width: is 30000; at most 16384"}),
    [](const ::testing::TestParamInfo<Malformed>& param_info) { return std::string(param_info.param.name); });

TEST(CalibrationFile, LineNumbersPointAtTheKey) {
  const std::string message = error_after("rest_us: 1500", "rest_us: fifteen");
  // The first rest_us is the pan joint's; find its line in the text.
  const std::string text = paper_text();
  const std::size_t at = text.find("rest_us:");
  const long line = 1 + std::count(text.begin(), text.begin() + long(at), '\n');
  EXPECT_NE(message.find("calib.yaml:" + std::to_string(line) + ":"), std::string::npos) << message;
}

}  // namespace
}  // namespace pantilt::io

namespace pantilt::io {
namespace {

TEST(CalibrationFile, ShippedExampleIsThePaperRig) {
  // examples/paper-rig.yaml is what format_calibration writes for the paper's rig: it cannot
  // drift from the format or the preset unnoticed.
  std::ifstream file(PANTILT_SOURCE_DIR "/examples/paper-rig.yaml");
  std::ostringstream shipped;
  shipped << file.rdbuf();
  EXPECT_EQ(shipped.str(), paper_text());
}

}  // namespace
}  // namespace pantilt::io
