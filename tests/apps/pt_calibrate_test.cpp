// pt_calibrate end to end: a pt_sim dataset calibrated as a user would, the result checked
// against truth.yaml within its own sigmas, then aimed with pt_aim; bad input exits 2 and
// writes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <opencv2/core.hpp>
#include <regex>
#include <sstream>
#include <tuple>
#include <vector>

#include "pantilt/core/units.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/number_format.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

using testing::run_tool;
using testing::slurp;
using testing::ToolRun;

namespace fs = std::filesystem;

class PtCalibrate : public ::testing::Test {
 protected:
  ToolRun run(const std::string& tool, const std::string& arguments) const {
    return run_tool(tool, arguments, dir_.path());
  }
  fs::path simulate(const std::string& preset, int seed) const {
    const fs::path out = dir_.path() / (preset + std::to_string(seed));
    const ToolRun r = run(PT_SIM_PATH, "--preset " + preset + " --seed " + std::to_string(seed) + " --no-images --out " + out.string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return out;
  }
  testing::TempDir dir_;
};

// Every output is prepared before any is written: an output that cannot be written (a URDF in
// a missing folder, a report directory that is a file, a camera export over a directory)
// leaves the earlier calibration and the other outputs as they were, and no temporary behind.
TEST_F(PtCalibrate, AnOutputThatCannotBeWrittenLeavesEveryEarlierOneAlone) {
  const fs::path dataset = simulate("paper", 22);
  const fs::path calib = dir_.path() / "calib.yaml";
  const fs::path report = dir_.path() / "report.txt";
  std::ofstream(calib) << "the earlier calibration\n";
  std::ofstream(report) << "the earlier report\n";
  std::ofstream(dir_.path() / "a-file") << "not a directory\n";
  fs::create_directory(dir_.path() / "a-directory");
  const std::string base = "--dataset " + dataset.string() + " --out " + calib.string() + " --report " + report.string();
  for (const std::string& bad : {" --urdf " + (dir_.path() / "missing" / "rig.urdf").string(),
                                 " --report-dir " + (dir_.path() / "a-file").string(),
                                 " --export-camera " + (dir_.path() / "a-directory").string()}) {
    const ToolRun r = run(PT_CALIBRATE_PATH, base + bad);
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(slurp(calib), "the earlier calibration\n") << bad;
    EXPECT_EQ(slurp(report), "the earlier report\n") << bad;
  }
  for (const auto& entry : fs::directory_iterator(dir_.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }
  // Through a symlink: the calibration lands in the link's target.
  fs::create_directory(dir_.path() / "kept");
  fs::create_symlink("kept/calib.yaml", dir_.path() / "link.yaml");
  ASSERT_EQ(run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + (dir_.path() / "link.yaml").string())
                .exit_code,
            0);
  EXPECT_TRUE(fs::is_symlink(dir_.path() / "link.yaml"));
  EXPECT_EQ(io::read_calibration(dir_.path() / "kept" / "calib.yaml").fit->method, "rigid");
}

TEST_F(PtCalibrate, RecoversTheTruthWithinItsSigmasAndAimsWithIt) {
  const fs::path dataset = simulate("paper", 21);
  const fs::path calib = dir_.path() / "calib.yaml";
  // The dataset has no images (so frames.csv names no depth): say that its corners are RGB-D.
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --noise rgbd --out " + calib.string() +
                                               " --report " + (dir_.path() / "report.txt").string() + " --report-dir " +
                                               (dir_.path() / "report").string() + " --urdf " +
                                               (dir_.path() / "rig.urdf").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Without images the report draws on a grey canvas: a PNG all the same.
  const io::ImageInfo picture = io::read_png_info(dir_.path() / "report/report.png");
  EXPECT_EQ(picture.width, 1600);
  EXPECT_EQ(slurp(dir_.path() / "report/report.txt"), slurp(dir_.path() / "report.txt"));
  EXPECT_NE(slurp(dir_.path() / "rig.urdf").find("<joint name=\"pan\" type=\"revolute\">"), std::string::npos);
  EXPECT_NE(r.out.find("method rigid: 39 frames, 2730 corners"), std::string::npos) << r.out;
  // Every output announced (issue 30).
  EXPECT_EQ(slurp(dir_.path() / "report.txt") + "wrote " + calib.string() + "\nwrote " + (dir_.path() / "report.txt").string() +
                "\nwrote " + (dir_.path() / "rig.urdf").string() + "\nwrote " + (dir_.path() / "report").string() +
                "/report.png and report.txt\n",
            r.out);
  const io::Calibration result = io::read_calibration(calib);
  const io::Calibration truth = io::read_calibration(dataset / "truth.yaml");
  ASSERT_TRUE(result.pan && result.tilt && result.fit);
  EXPECT_EQ(result.fit->method, "rigid");
  EXPECT_EQ(result.fit->corners, 2730);
  EXPECT_LE(result.fit->outlier_corners, 2);  // clean data: 5 sigma is next to never exceeded
  for (const auto& [estimated, true_axis, estimate] :
       {std::tuple{&result.model.pan_axis, &truth.model.pan_axis, &*result.pan},
        std::tuple{&result.model.tilt_axis, &truth.model.tilt_axis, &*result.tilt}}) {
    const double direction_deg = rad_to_deg(direction_difference_rad(*estimated, *true_axis));
    EXPECT_LT(direction_deg, 4 * estimate->sigma_direction_deg);
    EXPECT_LT((estimated->point() - true_axis->point()).norm() * 1e3, 4 * estimate->sigma_point_mm);
  }
  EXPECT_LT(std::abs(result.model.pan_servo.gain_rad_per_us() / truth.model.pan_servo.gain_rad_per_us() - 1) * 100,
            4 * result.pan->sigma_gain_pct);

  // Aim with the result: the target lands on the true rig's optical axis within millimetres.
  const Eigen::Vector3d target(0.3, -0.2, 2.0);
  const ToolRun aim = run(PT_AIM_PATH, "--calib " + calib.string() + " --target=0.3,-0.2,2.0 --json");
  ASSERT_EQ(aim.exit_code, 0) << aim.err;
  std::smatch pan;
  std::smatch tilt;
  ASSERT_TRUE(std::regex_search(aim.out, pan, std::regex("\"pan_us\": ([-0-9.e]+)")));
  ASSERT_TRUE(std::regex_search(aim.out, tilt, std::regex("\"tilt_us\": ([-0-9.e]+)")));
  // The pulses are for arriving from below: the true servos settle half their backlash short.
  const JointAngles actual = truth.model.angles_from_pulses(std::stod(pan[1]) - truth.model.pan_servo.backlash_us() / 2,
                                                            std::stod(tilt[1]) - truth.model.tilt_servo.backlash_us() / 2);
  const Eigen::Vector3d seen = truth.model.camera_from_world(target, actual.pan_rad, actual.tilt_rad);
  EXPECT_LT(std::hypot(seen.x(), seen.y()) * 1e3, 3.0) << "mm off the optical axis";
}

TEST_F(PtCalibrate, EveryMethodRunsAndTheDeskRigCalibratesFromPnpCorners) {
  const fs::path paper = simulate("paper", 22);
  for (const char* method : {"linear", "joint", "rigid", "refined"}) {
    const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + paper.string() + " --method " + method + " --out " +
                                                 (dir_.path() / (std::string(method) + ".yaml")).string());
    EXPECT_EQ(r.exit_code, 0) << method << ": " << r.err;
  }
  const fs::path desk = simulate("desk", 23);
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + desk.string() + " --out " + (dir_.path() / "desk.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PanTiltModel result = io::read_calibration(dir_.path() / "desk.yaml").model;
  const PanTiltModel truth = io::read_calibration(desk / "truth.yaml").model;
  EXPECT_LT((result.pan_axis.point() - truth.pan_axis.point()).norm() * 1e3, 5.0);
  EXPECT_LT((result.tilt_axis.point() - truth.tilt_axis.point()).norm() * 1e3, 5.0);
}

// S-shaped servos (pt_sim --servos s-shaped): paper seed 2's pan sweep shows its S at 4 of its
// sigmas; the summary says so with where it grows, and the file carries the sweep's bends. A
// shape pt_sim does not know is refused naming the three.
TEST_F(PtCalibrate, AnSBendTheSweepShowsIsToldAndKeptInTheFile) {
  const fs::path dataset = dir_.path() / "s-shaped";
  ASSERT_EQ(run(PT_SIM_PATH, "--preset paper --seed 2 --servos s-shaped --no-images --out " + dataset.string()).exit_code, 0);
  const fs::path out = dir_.path() / "s.yaml";
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::size_t told = r.out.find("its sweep shows an S-bend of ");
  ASSERT_NE(told, std::string::npos) << r.out;
  EXPECT_LT(told, r.out.find("\ntilt ")) << "pan's, not tilt's: " << r.out;
  EXPECT_NE(r.out.find("which grows as the cube of the\n      distance from rest"), std::string::npos) << r.out;
  const io::Calibration c = io::read_calibration(out);
  ASSERT_TRUE(c.pan.has_value());
  EXPECT_GT(std::abs(c.pan->sweep_s_bend_deg), 3 * c.pan->sigma_sweep_s_bend_deg);
  const ToolRun bad = run(PT_SIM_PATH, "--preset paper --servos s-shape --no-images --out " + (dir_.path() / "bad").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("must be preset, straight or s-shaped, not 's-shape' (did you mean 's-shaped'?)"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(dir_.path() / "bad"));
}

// Three board stations of the paper rig, whose pan servo bends by 1.8 deg at its ends: the
// calibration file carries pan's curve with its bend and 1-sigma, and the curve follows the
// true map over the calibrated pulses far closer than the line --servo-maps line gives.
TEST_F(PtCalibrate, SeveralStationsOfABendingServoGiveItsCurve) {
  const fs::path dataset = dir_.path() / "stations";
  ASSERT_EQ(run(PT_SIM_PATH, "--preset paper --seed 24 --stations 3 --no-images --out " + dataset.string()).exit_code, 0);
  const fs::path curve = dir_.path() / "curve.yaml";
  const fs::path line = dir_.path() / "line.yaml";
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --noise rgbd --out " + curve.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bends from a line by"), std::string::npos) << r.out;
  ASSERT_EQ(run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --noise rgbd --servo-maps line --out " + line.string())
                .exit_code,
            0);
  EXPECT_NE(slurp(curve).find("  curve:\n    scale_us: "), std::string::npos);
  EXPECT_EQ(slurp(line).find("curve:"), std::string::npos);
  const io::Calibration bent = io::read_calibration(curve);
  const ServoMap& truth = io::read_calibration(dataset / "truth.yaml").model.pan_servo;
  const ServoMap& fitted = bent.model.pan_servo;
  const ServoMap& straight = io::read_calibration(line).model.pan_servo;
  ASSERT_FALSE(fitted.curve().empty());
  ASSERT_TRUE(bent.pan && std::isfinite(bent.pan->sigma_bend_deg));
  double curve_miss = 0.0;
  double line_miss = 0.0;
  for (double pulse = fitted.calibrated_low_us(); pulse <= fitted.calibrated_high_us(); pulse += 10) {
    curve_miss = std::max(curve_miss, std::abs(fitted.angle_rad(pulse) - truth.angle_rad(pulse)));
    line_miss = std::max(line_miss, std::abs(straight.angle_rad(pulse) - truth.angle_rad(pulse)));
  }
  EXPECT_LT(3 * curve_miss, line_miss) << rad_to_deg(curve_miss) << " against " << rad_to_deg(line_miss) << " deg";
  const ToolRun bad = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --servo-maps spline --out " +
                                                 (dir_.path() / "bad.yaml").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--servo-maps must be curve or line, not 'spline'"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir_.path() / "bad.yaml"));
}

TEST_F(PtCalibrate, BadInputExitsTwoAndWritesNothing) {
  const fs::path dataset = simulate("paper", 24);
  const fs::path calib = dir_.path() / "calib.yaml";
  // Too few tilt frames: keep the header, the rest frame, the pan sweep and 3 tilt frames.
  {
    std::istringstream lines(slurp(dataset / "frames.csv"));
    std::string kept;
    std::string line;
    for (int i = 0; std::getline(lines, line) && i < 1 + 1 + 28 + 3; ++i) kept += line + "\n";
    std::ofstream(dataset / "frames.csv") << kept;
    // corners.csv still names the dropped frames: remove their rows too.
    std::istringstream corner_lines(slurp(dataset / "corners.csv"));
    std::string corners;
    while (std::getline(corner_lines, line)) {
      if (line.rfind("frame", 0) == 0 || std::stoi(line) <= 31) corners += line + "\n";
    }
    std::ofstream(dataset / "corners.csv") << corners;
  }
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the tilt sweep has 3 frames; at least 5 are needed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
  r = run(PT_CALIBRATE_PATH, "--dataset " + (dir_.path() / "none").string() + " --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not a dataset directory"), std::string::npos) << r.err;
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method magic --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--method must be auto, bundle, rigid, refined, joint or linear, not 'magic'"), std::string::npos)
      << r.err;
  // Misspelt (issue 30): the nearest value, and the nearest option, as "did you mean".
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --method rigd --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("not 'rigd' (did you mean 'rigid'?)"), std::string::npos) << r.err;
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --methd rigid --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("pt_calibrate: unknown option --methd: did you mean --method?"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
  // The bundle method fits pixels, which corners.csv does not hold; refining the intrinsics
  // is the bundle method's.
  r = run(PT_CALIBRATE_PATH, "--dataset " + simulate("paper", 25).string() + " --method bundle --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("has no pixel; the bundle method fits the corners' pixels"), std::string::npos) << r.err;
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --intrinsics refine --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--intrinsics refine needs the bundle method, which needs the corners' pixels"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(fs::exists(calib));
}

// Intrinsics from a calibration tool's file (ROS camera_info here) replace rig.yaml's, go into
// the calibration file, and come out again in OpenCV's format; a file that does not fit is
// refused naming the field or the sizes, and nothing is written.
TEST_F(PtCalibrate, TakesTheCameraFromAnOpenCvOrRosFileAndExportsItForOpenCv) {
  const fs::path dataset = simulate("desk", 3);
  const PinholeCamera rig = io::read_dataset(dataset).rig.camera;
  const fs::path ros = dir_.path() / "camera_info.yaml";
  const auto write_ros = [&](int width, double fx, const std::string& skew) {
    std::ofstream(ros) << "image_width: " << width << "\nimage_height: " << rig.height
                       << "\ncamera_matrix: {rows: 3, cols: 3, data: [" << io::shortest_decimal(fx) << ", " << skew << ", "
                       << io::shortest_decimal(rig.cx) << ", 0, " << io::shortest_decimal(rig.fy) << ", "
                       << io::shortest_decimal(rig.cy) << ", 0, 0, 1]}\ndistortion_model: plumb_bob\n"
                       << "distortion_coefficients: {rows: 1, cols: 5, data: [-0.05, 0.01, 0, 0, 0]}\n";
  };
  const fs::path calib = dir_.path() / "calib.yaml";
  const fs::path exported = dir_.path() / "camera.yaml";
  write_ros(rig.width, rig.fx * 1.01, "0");
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --camera-file " + ros.string() + " --out " +
                                         calib.string() + " --export-camera " + exported.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const PinholeCamera used = io::read_calibration(calib).model.camera;
  EXPECT_EQ(used.fx, rig.fx * 1.01);
  EXPECT_EQ(used.distortion[0], -0.05);
  EXPECT_EQ(slurp(exported).rfind("%YAML:1.0\n", 0), 0u);
  cv::FileStorage fs(exported.string(), cv::FileStorage::READ);
  cv::Mat k;
  fs["camera_matrix"] >> k;
  ASSERT_EQ(k.rows, 3);
  EXPECT_EQ(k.at<double>(0, 0), used.fx);
  EXPECT_EQ(k.at<double>(1, 2), used.cy);

  fs::remove(calib);
  write_ros(rig.width, rig.fx, "0.5");
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --camera-file " + ros.string() + " --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(ros.string() + ":3: camera_matrix.data: the skew"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
  write_ros(rig.width * 2, rig.fx, "0");
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --camera-file " + ros.string() + " --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the camera file's image is " + std::to_string(rig.width * 2)), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
}

// Issue 29: two outputs on one file (by name, through "./", a symlink or a hard link) or an
// output over the dataset's own input are refused before any work, naming both; --detect-only
// refuses the outputs it would not write; the rest frame without corners and a header-only
// corners.csv are named as such.
TEST_F(PtCalibrate, OutputsThatCollideOrReplaceAnInputAreRefusedBeforeAnyWork) {
  const fs::path dataset = simulate("paper", 26);
  const std::string d = "--dataset " + dataset.string();
  const std::string f = (dir_.path() / "f.yaml").string();
  fs::create_symlink("f.yaml", dir_.path() / "link.yaml");
  fs::create_hard_link(dataset / "rig.yaml", dir_.path() / "hard.yaml");
  const std::string frames = slurp(dataset / "frames.csv");
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {" --out " + f + " --report " + f, "given for --out and for --report"},
           {" --out " + f + " --export-camera " + f, "given for --out and for --export-camera"},
           {" --out " + f + " --urdf " + (dir_.path() / "." / "f.yaml").string(), "(--out) and "},
           {" --out " + f + " --report " + (dir_.path() / "link.yaml").string(), "are one file"},
           {" --out " + (dataset / "frames.csv").string(), "--out would be written over the dataset's frames.csv"},
           {" --out " + (dataset / ".." / dataset.filename() / "rig.yaml").string(), "over the dataset's rig.yaml"},
           {" --out " + (dir_.path() / "hard.yaml").string(), "over the dataset's rig.yaml"},
           {" --out " + f + " --report-dir " + dir_.path().string() + " --report " + (dir_.path() / "report.txt").string(),
            "--report-dir's report.txt"},
           {" --detect-only --out " + f, "--detect-only finds the board and calibrates nothing, so it writes no --out"},
       }) {
    const ToolRun r = run(PT_CALIBRATE_PATH, d + arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_NE(r.err.find(expected), std::string::npos) << arguments << ": " << r.err;
    EXPECT_FALSE(fs::exists(f)) << arguments;
    EXPECT_EQ(slurp(dataset / "frames.csv"), frames);
  }
  EXPECT_EQ(io::read_dataset(dataset).rig.board.cols, 10);  // rig.yaml untouched through the hard link

  // The rest frame's corners missing, or none at all.
  const std::string corners = slurp(dataset / "corners.csv");
  std::istringstream lines(corners);
  std::string line;
  std::string header;
  std::string without_rest;
  while (std::getline(lines, line)) {
    if (header.empty()) header = line + "\n";
    if (line.rfind("0,", 0) != 0) without_rest += line + "\n";
  }
  std::ofstream(dataset / "corners.csv") << without_rest;
  ToolRun r = run(PT_CALIBRATE_PATH, d + " --out " + f);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("frame 0, the rest frame (both rest pulses, the world frame), has no corners in corners.csv"),
            std::string::npos)
      << r.err;
  std::ofstream(dataset / "corners.csv") << header;
  r = run(PT_CALIBRATE_PATH, d + " --out " + f);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("corners.csv holds no corner (only its header?)"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f));
}

// Issue 29: a camera file is checked as rig.yaml's camera is (one check, PinholeCamera::problem),
// naming the file, the line and the field: numbers no camera has and lenses that fold or
// scale beyond any lens; --intrinsics estimate with a camera file, and --export-camera of a
// nominal camera, are refused instead of ignoring the file or exporting a guess.
TEST_F(PtCalibrate, ACameraFileIsCheckedAsRigYamlIsAndNothingIsIgnoredOrGuessed) {
  const fs::path dataset = simulate("paper", 27);
  const fs::path file = dir_.path() / "camera.yaml";
  const fs::path calib = dir_.path() / "calib.yaml";
  const auto write = [&](const std::string& k, const std::string& d) {
    std::ofstream(file) << "%YAML:1.0\n---\nimage_width: 1920\nimage_height: 1080\ncamera_matrix: !!opencv-matrix\n"
                        << "   rows: 3\n   cols: 3\n   dt: d\n   data: [ " << k << " ]\n"
                        << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ " << d
                        << " ]\n";
  };
  const std::string k = "1081, 0, 959.5, 0, 1081, 539.5, 0, 0, 1";
  for (const auto& [matrix, distortion, expected] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"1e300, 0, 959.5, 0, 1081, 539.5, 0, 0, 1", "0, 0, 0, 0, 0", ":9: camera_matrix.data: fx is 1e+300"},
           {"1081, 0, -5000, 0, 1081, 539.5, 0, 0, 1", "0, 0, 0, 0, 0", ":9: camera_matrix.data: cx is -5000"},
           {k, "1e300, 0, 0, 0, 0", ":14: distortion_coefficients.data: (k1 k2 p1 p2 k3 = 1e+300 0 0 0 0) has no inverse"},
           {k, "50, 0, 0, 0, 0", "scales the distance from the centre by 4.09"},
           {k, "-1, 0, 0, 0, 0", "has no inverse (the lens' map folds over before it)"},
       }) {
    write(matrix, distortion);
    const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --camera-file " + file.string() +
                                                 " --out " + calib.string());
    EXPECT_EQ(r.exit_code, 2) << expected;
    EXPECT_EQ(r.err.find("pt_calibrate: " + file.string() + ":"), 0u) << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(calib));
  }
  write(k, "-0.1, 0.02, 0, 0, 0");
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --camera-file " + file.string() +
                                         " --intrinsics estimate --out " + calib.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--intrinsics estimate estimates the camera from the sweep alone, so --camera-file would be ignored"),
            std::string::npos)
      << r.err;
  // corners.csv and a rig.yaml without intrinsics: the camera is nominal, not exported.
  std::string rig = slurp(dataset / "rig.yaml");
  const std::size_t fx = rig.find("  fx:");
  const std::size_t distortion_end = rig.find('\n', rig.find("  distortion:"));
  rig.erase(fx, distortion_end + 1 - fx);
  std::ofstream(dataset / "rig.yaml") << rig;
  r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string() + " --export-camera " +
                                 (dir_.path() / "exported.yaml").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--export-camera: the calibration's camera is nominal"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib));
  EXPECT_FALSE(fs::exists(dir_.path() / "exported.yaml"));
}

// Issue 30: the summary names the outlier frames, with their outlier corners.
TEST_F(PtCalibrate, TheSummaryNamesTheOutlierFrames) {
  const fs::path dataset = simulate("paper", 28);
  std::istringstream lines(slurp(dataset / "corners.csv"));
  std::string line;
  std::string corners;
  while (std::getline(lines, line)) {
    // Frame 5's first four rows of corners 50 mm to the right: more than half its corners off.
    if (line.rfind("5,", 0) == 0 && std::stoi(line.substr(2)) < 4) {
      std::vector<std::string> fields;
      std::istringstream in(line);
      for (std::string field; std::getline(in, field, ',');) fields.push_back(field);
      fields[3] = io::shortest_decimal(std::stod(fields[3]) + 0.05);
      line = fields[0] + "," + fields[1] + "," + fields[2] + "," + fields[3] + "," + fields[4] + "," + fields[5];
    }
    corners += line + "\n";
  }
  std::ofstream(dataset / "corners.csv") << corners;
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + (dir_.path() / "c.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("outlier frames \\(more than a quarter of their corners\\): 5 \\([0-9]+ of 70\\)\n")))
      << r.out;
}

// Issue 30: the URDF and the camera of an existing calibration, exported without calibrating
// again, byte for byte what the calibration run wrote; what would calibrate is refused.
TEST_F(PtCalibrate, ExportsTheUrdfAndTheCameraFromAnExistingCalibration) {
  const fs::path dataset = simulate("desk", 5);
  const fs::path calib = dir_.path() / "calib.yaml";
  ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + calib.string() + " --urdf " +
                                         (dir_.path() / "first.urdf").string() + " --export-camera " +
                                         (dir_.path() / "first-camera.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run(PT_CALIBRATE_PATH, "--calib " + calib.string() + " --urdf " + (dir_.path() / "again.urdf").string() +
                                 " --export-camera " + (dir_.path() / "again-camera.yaml").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "wrote " + (dir_.path() / "again.urdf").string() + "\nwrote " +
                       (dir_.path() / "again-camera.yaml").string() + "\n");
  EXPECT_EQ(slurp(dir_.path() / "again.urdf"), slurp(dir_.path() / "first.urdf"));
  EXPECT_EQ(slurp(dir_.path() / "again-camera.yaml"), slurp(dir_.path() / "first-camera.yaml"));
  for (const auto& [arguments, expected] : std::vector<std::pair<std::string, std::string>>{
           {" --urdf " + (dir_.path() / "x.urdf").string() + " --out x.yaml", "--out belongs to a calibration"},
           {"", "--calib needs --urdf and/or --export-camera"},
           {" --urdf " + calib.string(), "--urdf would be written over --calib"},
       }) {
    r = run(PT_CALIBRATE_PATH, "--calib " + calib.string() + arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_NE(r.err.find(expected), std::string::npos) << arguments << ": " << r.err;
  }
  EXPECT_EQ(io::read_calibration(calib).fit->method, "rigid");
}

// frames.csv's rows in another order than capture (reversed): the frames are taken in the
// frame column's order, so the calibration is the ordered dataset's, to the last digit; absurd
// noise sigmas are refused before any work (issue 28).
TEST_F(PtCalibrate, RowsOutOfOrderGiveTheOrderedCalibrationAndAbsurdSigmasAreRefused) {
  const fs::path dataset = simulate("paper", 26);
  const fs::path reversed = dir_.path() / "reversed";
  fs::copy(dataset, reversed, fs::copy_options::recursive);
  std::istringstream lines(slurp(dataset / "frames.csv"));
  std::string header;
  std::getline(lines, header);
  std::vector<std::string> rows;
  for (std::string line; std::getline(lines, line);) rows.push_back(line);
  std::ofstream out(reversed / "frames.csv");
  out << header << "\n";
  for (auto row = rows.rbegin(); row != rows.rend(); ++row) out << *row << "\n";
  out.close();
  const auto without_date_and_dataset = [](std::string text) {
    text = std::regex_replace(text, std::regex("\n  date: [^\n]*"), "");
    return std::regex_replace(text, std::regex("\n  dataset: [^\n]*"), "");
  };
  ASSERT_EQ(run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out a.yaml").exit_code, 0);
  const ToolRun r = run(PT_CALIBRATE_PATH, "--dataset " + reversed.string() + " --out b.yaml");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(without_date_and_dataset(slurp(dir_.path() / "a.yaml")), without_date_and_dataset(slurp(dir_.path() / "b.yaml")));
  for (const char* absurd : {"--noise isotropic --sigma-mm 1e-200", "--pixel-sigma 1e-9", "--pixel-sigma 1e9"}) {
    const ToolRun bad = run(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out c.yaml " + std::string(absurd));
    EXPECT_EQ(bad.exit_code, 2) << absurd;
    EXPECT_NE(bad.err.find(" is "), std::string::npos) << bad.err;
    EXPECT_TRUE(bad.err.find("--sigma-mm is 1e-200") != std::string::npos || bad.err.find("--pixel-sigma is") != std::string::npos)
        << bad.err;
    EXPECT_FALSE(fs::exists(dir_.path() / "c.yaml"));
  }
}

}  // namespace
}  // namespace pantilt
