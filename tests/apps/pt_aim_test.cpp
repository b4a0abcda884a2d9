// pt_aim end to end: a calibration file written to disk, the binary run as a user runs it,
// its JSON checked against forward kinematics, and its exit codes.
#include <gtest/gtest.h>

#include <algorithm>
#include <sys/wait.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "pantilt/core/aim.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/sim/presets.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

using testing::run_tool;
using testing::slurp;
using testing::ToolRun;

class PtAim : public ::testing::Test {
 protected:
  void SetUp() override { io::write_calibration(calib_, {model_}); }

  ToolRun run(const std::string& arguments) const { return run_tool(PT_AIM_PATH, arguments, dir_.path()); }

  static double json_value(const std::string& json, const std::string& key) {
    std::smatch match;
    const std::regex pattern("\"" + key + "\": ([-+0-9.eE]+)");
    if (!std::regex_search(json, match, pattern)) {
      ADD_FAILURE() << "no " << key << " in " << json;
      return NAN;
    }
    return std::stod(match[1]);
  }

  static std::string target_arg(const Eigen::Vector3d& t) {
    std::ostringstream text;
    text.precision(17);
    text << "--target=" << t.x() << "," << t.y() << "," << t.z();
    return text.str();
  }

  testing::TempDir dir_;
  PanTiltModel model_ = sim::paper_model();
  std::filesystem::path calib_ = dir_.path() / "calib.yaml";
};

TEST_F(PtAim, JsonAimPutsTheTargetOnTheOpticalAxis) {
  const Eigen::Vector3d target = model_.world_from_camera(Eigen::Vector3d(0, 0, 2.5), 0.3, -0.2);
  const ToolRun r = run("--calib " + calib_.string() + " " + target_arg(target) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"status\": \"ok\""), std::string::npos) << r.out;
  EXPECT_NEAR(json_value(r.out, "pan_rad"), 0.3, 1e-9);
  EXPECT_NEAR(json_value(r.out, "tilt_rad"), -0.2, 1e-9);
  EXPECT_NEAR(json_value(r.out, "pan_us"), model_.pan_servo.pulse_us(0.3), 1e-6);
  EXPECT_NEAR(json_value(r.out, "tilt_us"), model_.tilt_servo.pulse_us(-0.2), 1e-6);
  EXPECT_NEAR(json_value(r.out, "range_m"), 2.5, 1e-9);
  EXPECT_LT(json_value(r.out, "residual_m"), 1e-9);
  EXPECT_GE(json_value(r.out, "iterations"), 1);
}

// A calibration with its uncertainty: each aim's predicted 1-sigma error in the text and the
// JSON, larger for a target beyond the calibrated pulses, whose warning says by how much; a
// file without uncertainty predicts nothing (null).
TEST_F(PtAim, EachAimPredictsItsErrorFromTheCalibrationsUncertainty) {
  const Eigen::Vector3d inside = model_.world_from_camera(Eigen::Vector3d(0, 0, 2.0), 0.1, 0.0);
  ToolRun r = run("--calib " + calib_.string() + " " + target_arg(inside) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("\"predicted_sigma_mm\": null, \"predicted_sigma_px\": null"), std::string::npos) << r.out;
  io::Calibration calibration{model_};
  calibration.model.pan_servo = model_.pan_servo.with_calibrated_range(1250, 1750);
  calibration.model.tilt_servo = model_.tilt_servo.with_calibrated_range(1350, 1650);
  calibration.pan = io::JointEstimate{0.004, 0.5, 0.06, NAN, NAN, 0.02};
  calibration.tilt = io::JointEstimate{0.009, 2.2, 0.16, NAN, NAN, 0.02};
  io::write_calibration(calib_, calibration);
  r = run("--calib " + calib_.string() + " " + target_arg(inside) + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double near_mm = json_value(r.out, "predicted_sigma_mm"), near_px = json_value(r.out, "predicted_sigma_px");
  // 0.02 deg of settling and the 0.5 us step on each servo at 2 m: about 1 mm, 0.5 px.
  EXPECT_GT(near_mm, 0.7);
  EXPECT_LT(near_mm, 2.0);
  EXPECT_NEAR(near_px, near_mm / 2000 * model_.camera.fx, 0.01 * near_px);
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  const Eigen::Vector3d beyond = model_.world_from_camera(Eigen::Vector3d(0, 0, 2.0), 0.8, 0.0);
  r = run("--calib " + calib_.string() + " " + target_arg(beyond));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("predicted "), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("its map is extrapolated there"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(predicted error "), std::string::npos) << r.err;
  r = run("--calib " + calib_.string() + " " + target_arg(beyond) + " --json");
  EXPECT_GT(json_value(r.out, "predicted_sigma_mm"), 3 * near_mm);
}

TEST_F(PtAim, AnyPixelAndCurrentPose) {
  const Eigen::Vector2d pixel(400, 300);
  const Eigen::Vector3d target = model_.world_from_camera(1.7 * model_.camera.ray(pixel), -0.5, 0.3);
  const ToolRun r = run("--calib " + calib_.string() + " " + target_arg(target) +
                    " --pixel 400,300 --from 1100,1700 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const double pan = json_value(r.out, "pan_rad");
  const double tilt = json_value(r.out, "tilt_rad");
  EXPECT_NEAR((model_.camera.project(model_.camera_from_world(target, pan, tilt)) - pixel).norm(), 0.0, 1e-6);
}

TEST_F(PtAim, TextOutputAndEverySolver) {
  const Eigen::Vector3d target(0.2, -0.1, 2.0);
  for (const char* solver : {"newton", "jacobian-transpose", "ideal"}) {
    const ToolRun r = run("--calib " + calib_.string() + " " + target_arg(target) + " --solver " + solver);
    EXPECT_EQ(r.exit_code, 0) << solver << ": " << r.err;
    EXPECT_NE(r.out.find("status      ok"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(" deg "), std::string::npos) << r.out;
    EXPECT_NE(r.out.find(std::string("(") + solver + ")"), std::string::npos) << r.out;
  }
}

TEST_F(PtAim, UnreachableTargetExitsThree) {
  const ToolRun r = run("--calib " + calib_.string() + " --target=-2,0,-1 --json");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.out.find("\"status\": \"out_of_limits\""), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("limits"), std::string::npos) << r.err;
}

TEST_F(PtAim, BadInputExitsTwoWithAMessage) {
  struct Case {
    std::string arguments;
    std::string expected_in_stderr;
  };
  std::ofstream(dir_.path() / "broken.yaml") << "format: pantilt-calibration/1\ncamera: {width: 640}\n";
  const std::string calib = "--calib " + calib_.string() + " ";
  const std::vector<Case> cases{
      {"--calib /nonexistent.yaml --target 0,0,1", "/nonexistent.yaml"},
      {"--calib " + (dir_.path() / "broken.yaml").string() + " --target 0,0,1", "broken.yaml:2: camera: missing key 'height'"},
      {calib + "--target 0,1", "--target '0,1': expected 3"},
      {calib + "--target 0,x,1", "'x' is not a decimal number"},
      {calib + "--target=0x10,0,2", "'0x10' is not a decimal number"},
      {calib + "--target 0,0,1 --pixel=0x10,5", "'0x10' is not a decimal number"},
      {calib + "--target inf,0,1", "'inf' is not a decimal number"},
      {calib + "--target 1e999,0,1", "'1e999' is too large to be a number"},
      {calib + "--target 0,0,1 --settle-timeout nan", "--settle-timeout nan: must be a positive number"},
      {calib + "--target 0,0,1 --settle-timeout -1", "--settle-timeout -1: must be a positive number"},
      {"--device /dev/null --pulses 99999,1500", "--pulses: pan 99999 us is outside 500..2500 us"},
      {"--device /dev/null --pulses 1500,2600", "--pulses: tilt 2600 us is outside 500..2500 us"},
      {"--device /dev/null --pulses 1500,1500 " + calib + "--target 0,0,1", "cannot be combined with --target"},
      {calib + "--target 0,0,1 --pixel 5000,10", "outside the 1920 x 1080 image"},
      {calib + "--target 0,0,1 --from 3000,1500", "--from: pan 3000"},
      {calib + "--target 0,0,1 --solver magic", "solver"},
      {"--target 0,0,1", "--calib and --target are needed to aim"},
      {"--pulses 1500,1500", "--pulses needs --device"},
  };
  for (const Case& c : cases) {
    const ToolRun r = run(c.arguments);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.out << r.err;
    EXPECT_NE(r.err.find(c.expected_in_stderr), std::string::npos) << c.arguments << ":\n" << r.err;
  }
}

// With --json every run prints one JSON object on stdout, a refused input included.
TEST_F(PtAim, JsonReportsErrorsAsJson) {
  for (const std::string& arguments : std::vector<std::string>{"--calib /nonexistent.yaml --target 0,0,1 --json",
                                      "--calib " + calib_.string() + " --target=0x10,0,2 --json",
                                      "--device /dev/null --pulses 99999,1500 --json"}) {
    const ToolRun r = run(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_EQ(r.out.rfind("{\"status\": \"error\", ", 0), 0u) << arguments << ": " << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    EXPECT_NE(r.out.find("\"pan_us\": null"), std::string::npos) << r.out;
  }
}

// A tiny decimal is a number (near zero), not "not a finite number".
TEST_F(PtAim, DenormalNumbersAreNumbers) {
  const ToolRun r = run("--calib " + calib_.string() + " --target=1e-320,0,2");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// A target on the pan axis: no pan turns the ray to it (the axes sit centimetres from the
// camera). Unreachable, saying why, and no pulse printed for a failed aim.
TEST_F(PtAim, ATargetOnThePanAxisIsUnreachableAndPrintsNoPulse) {
  for (const double along : {-2.0, -0.5, 1.0, 2.0}) {
    const Eigen::Vector3d target = model_.pan_axis.point() + along * model_.pan_axis.direction();
    const ToolRun text = run("--calib " + calib_.string() + " " + target_arg(target));
    EXPECT_EQ(text.exit_code, 3) << along << ": " << text.out << text.err;
    EXPECT_NE(text.out.find("status      unreachable"), std::string::npos) << along << ": " << text.out;
    EXPECT_NE(text.out.find("from the pan axis"), std::string::npos) << text.out;
    EXPECT_EQ(text.out.find(" us "), std::string::npos) << text.out;
    const ToolRun json = run("--calib " + calib_.string() + " " + target_arg(target) + " --json");
    EXPECT_NE(json.out.find("\"status\": \"unreachable\""), std::string::npos) << json.out;
    EXPECT_NE(json.out.find("\"pan_us\": null, \"tilt_us\": null"), std::string::npos) << json.out;
  }
}

// Issue 29: a target in millimetres is warned about; an empty --target does not swallow the
// next option; a pixel where the camera's distortion has no inverse is refused, never aimed.
TEST_F(PtAim, MillimetresAreWarnedAndAPixelWithoutARayIsRefused) {
  const std::string calib = "--calib " + calib_.string();
  ToolRun r = run(calib + " --target=400,-300,2000");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("m away; --target is in metres (were these millimetres?"), std::string::npos) << r.err;
  r = run(calib + " --target= --json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--target needs X,Y,Z in metres, not the option --json"), std::string::npos) << r.err;
  r = run(calib + " --target=0.2,0,2 --pixel -100,-100");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("lies outside the 1920 x 1080 image"), std::string::npos) << r.err;
  // A calibration file whose lens folds (k1 = -1) is refused as it is read.
  PanTiltModel folded = model_;
  folded.camera.distortion = {-1.0, 0, 0, 0, 0};
  std::ofstream(dir_.path() / "folded.yaml") << io::format_calibration({folded});
  r = run("--calib " + (dir_.path() / "folded.yaml").string() + " --target=0.2,0,2 --pixel 1500,540");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("camera.distortion: (k1 k2 p1 p2 k3 = -1 0 0 0 0) has no inverse"), std::string::npos) << r.err;
}

TEST_F(PtAim, HelpExplainsAndExitsZero) {
  const ToolRun r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* word : {"--calib", "--target", "--pixel", "--from", "--solver", "--json", "Exit codes"}) {
    EXPECT_NE(r.out.find(word), std::string::npos) << word;
  }
  // The solver's names, not CLI11's enum mapping (issue 30).
  EXPECT_NE(r.out.find("--solver newton|jacobian-transpose|ideal"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("ENUM"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pantilt
