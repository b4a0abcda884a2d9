// The live calibration loop on one machine: pt_fwsim (the real firmware ELF on simavr, behind a
// pty) and pt_calibrate --device with the sim:paper camera, which renders the paper rig at the
// pose the board's measured pulse widths imply. The calibration it makes recovers the truth
// within its sigmas; the dataset it saved calibrates again offline to the same numbers; its
// errors exit 2 (input) and 4 (the board) with the reason. A webcam without intrinsics
// calibrates its lens in the same session.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <thread>
#include <tuple>

#include "pantilt/core/units.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/scenario.hpp"
#include "support/eigen_near.hpp"
#include "support/fwsim_process.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

namespace fs = std::filesystem;
using testing::run_tool;
using testing::ToolRun;

/// Each axis within `sigmas` of its reported 1-sigma of the truth (direction and point), and
/// the pan gain too. Returns the largest point error, mm.
double expect_axes_within(const io::Calibration& result, const PanTiltModel& truth, double sigmas) {
  double worst_point_mm = 0.0;
  if (!result.pan || !result.tilt) {
    ADD_FAILURE() << "the calibration file has no sigmas";
    return worst_point_mm;
  }
  for (const auto& [estimated, true_axis, estimate] :
       {std::tuple{&result.model.pan_axis, &truth.pan_axis, &*result.pan},
        std::tuple{&result.model.tilt_axis, &truth.tilt_axis, &*result.tilt}}) {
    const double direction_deg = rad_to_deg(direction_difference_rad(*estimated, *true_axis));
    const double point_mm = (estimated->point() - true_axis->point()).norm() * 1e3;
    std::cout << "axis: " << direction_deg / estimate->sigma_direction_deg << " and " << point_mm / estimate->sigma_point_mm
              << " sigma (direction, point)\n";
    EXPECT_LT(direction_deg, sigmas * estimate->sigma_direction_deg);
    EXPECT_LT(point_mm, sigmas * estimate->sigma_point_mm);
    worst_point_mm = std::max(worst_point_mm, point_mm);
  }
  EXPECT_LT(std::abs(result.model.pan_servo.gain_rad_per_us() / truth.pan_servo.gain_rad_per_us() - 1) * 100,
            sigmas * result.pan->sigma_gain_pct);
  return worst_point_mm;
}

/// A live session's setting: a folder, the simulated board behind its pty, and where the
/// session's dataset and calibration go.
class PtCalibrateLive : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(fs::exists(board_.port())); }
  /// pt_calibrate's live session through the board, writing dataset_ and calib_, with
  /// `arguments` (the camera and the sweep's options).
  ToolRun session(const std::string& arguments) const {
    return run_tool(PT_CALIBRATE_PATH,
                    "--device " + board_.port().string() + " --save-dataset " + dataset_.string() + " --out " +
                        calib_.string() + " --settle 0 " + arguments,
                    dir_.path());
  }
  testing::TempDir dir_;
  testing::FwsimProcess board_{dir_.path(), PT_FWSIM_PATH, PT_FIRMWARE_ELF};
  const fs::path dataset_ = dir_.path() / "session";
  const fs::path calib_ = dir_.path() / "calib.yaml";
};

TEST_F(PtCalibrateLive, TheSimulatedRigCalibratesItselfThroughTheSimulatedBoard) {
  const fs::path& dataset = dataset_;
  const fs::path& calib = calib_;
  const ToolRun r = session("--camera sim:paper");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("live session: pantilt-fw"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(from the rest frame)"), std::string::npos) << r.err;
  // 1 + 25 + 11 frames of the cross and 8 diagonal poses.
  EXPECT_NE(r.err.find("captured 45 frames, the board seen in 45"), std::string::npos) << r.err;

  const io::Dataset saved = io::read_dataset(dataset);
  EXPECT_EQ(saved.frames.size(), 45u);
  EXPECT_EQ(saved.rest_frame, 0);
  const io::Calibration result = io::read_calibration(calib);
  // The board's limits (pt_fwsim's firmware: 600..2400 us) are the calibration's (issue 29).
  EXPECT_EQ(saved.rig.pan_servo.min_us(), 600);
  EXPECT_EQ(result.model.pan_servo.min_us(), 600);
  EXPECT_EQ(result.model.tilt_servo.max_us(), 2400);
  const PanTiltModel truth = sim::true_calibration(sim::paper_scenario(1));
  // The sim camera's truth is saved with the dataset, as pt_sim saves it.
  // (to the last bits: the axis is canonicalised again when read)
  EXPECT_EIGEN_NEAR(io::read_calibration(dataset / "truth.yaml").model.pan_axis.point(), truth.pan_axis.point(), 1e-15);
  // 4 sigma: a test that fails one run in ~15,000 per quantity by chance.
  expect_axes_within(result, truth, 4.0);
  EXPECT_LT(std::abs(result.model.tilt_servo.gain_rad_per_us() / truth.tilt_servo.gain_rad_per_us() - 1) * 100,
            4 * result.tilt->sigma_gain_pct);
  // The preset's servos have 3 us of backlash; the session's sweep shows it both ways.
  EXPECT_NEAR(result.model.pan_servo.backlash_us(), 3.0, 1.5);

  // Offline again from what the session saved: the same calibration.
  const fs::path again = dir_.path() / "again.yaml";
  const ToolRun offline = run_tool(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + again.string(), dir_.path());
  ASSERT_EQ(offline.exit_code, 0) << offline.err;
  EXPECT_EQ(io::read_calibration(again).model.pan_axis.point(), result.model.pan_axis.point());

  // The user's acceptance test: pt_check aims corners of the board through the same board and
  // measures them with the same camera; its RMSE is pt_eval's (truth-based, on the dataset's
  // calibration) within what 20 targets and a few seeds scatter.
  const fs::path checked = dir_.path() / "check";
  const ToolRun check = run_tool(PT_CHECK_PATH,
                                 "--calib " + calib.string() + " --device " + board_.port().string() +
                                     " --camera sim:paper --settle 0 --rest-looks 4 --targets 20 --out " + checked.string(),
                                 dir_.path());
  ASSERT_EQ(check.exit_code, 0) << check.out << check.err;
  EXPECT_NE(check.err.find("target 20/20"), std::string::npos) << check.err;
  EXPECT_NE(check.out.find("wrote " + (checked / "check").string() + ".md, .csv (per target) and .png"), std::string::npos)
      << check.out;
  for (const char* file : {"check.md", "check.csv", "check.png"}) EXPECT_TRUE(fs::exists(checked / file)) << file;
  std::ifstream csv(checked / "check.csv");
  const std::size_t rows = std::size_t(std::count(std::istreambuf_iterator<char>(csv), std::istreambuf_iterator<char>(), '\n'));
  EXPECT_EQ(rows, 21u);  // the header and one row per target
  const auto rmse_px = [](const std::string& table) {
    const std::size_t row = table.find("| pantilt |");
    return row == std::string::npos ? -1.0 : std::stod(table.substr(row + 11));
  };
  const ToolRun truth_run = run_tool(PT_EVAL_PATH, "--dataset " + dataset.string() + " --methods pantilt --seeds 3", dir_.path());
  ASSERT_EQ(truth_run.exit_code, 0) << truth_run.err;
  const double check_px = rmse_px(check.out);
  const double eval_px = rmse_px(truth_run.out);
  std::cout << "pt_check " << check_px << " px, pt_eval " << eval_px << " px\n";
  EXPECT_GT(check_px, 0.5 * eval_px) << check.out << truth_run.out;
  EXPECT_LT(check_px, 1.6 * eval_px) << check.out << truth_run.out;
}

// A webcam nobody calibrated: the sim:webcam camera (a ~90 deg lens, k1 -0.27) and a rig.yaml
// that gives only the image size. The session's diagonal poses take the board towards the
// image's corners; calibrateCamera on the sweep starts the intrinsics and the bundle fit
// refines them with the rig: the camera and the axes within 4 of their sigmas of the truth.
TEST_F(PtCalibrateLive, AWebcamWithoutIntrinsicsCalibratesItselfAndItsLens) {
  const fs::path rig = dir_.path() / "rig.yaml";
  std::ofstream(rig) << "format: pantilt-dataset/1\ncamera: {width: 1280, height: 720}\n"
                        "board: {cols: 9, rows: 6, square_m: 0.03}\n"
                        "servo: {pan_rest_us: 1500, tilt_rest_us: 1500, pan_gain_rad_per_us: 0.0015707963267948967, "
                        "tilt_gain_rad_per_us: 0.0015707963267948967}\n";
  const fs::path& dataset = dataset_;
  const fs::path& calib = calib_;
  const ToolRun r = session("--camera sim:webcam --rig " + rig.string() + " --pan-frames 17 --tilt-frames 9");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("9 frames, 8 diagonal"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("captured 35 frames, the board seen in 35"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("intrinsics estimated from 35 frames by calibrateCamera"), std::string::npos) << r.out;
  const io::Calibration result = io::read_calibration(calib);
  const PanTiltModel truth = io::read_calibration(dataset / "truth.yaml").model;
  ASSERT_TRUE(result.camera && result.camera->sigma && result.pan && result.tilt);
  EXPECT_EQ(result.camera->source, "estimated");
  EXPECT_EQ(result.fit->method, "bundle");
  const std::array<double, 9>& sigma = *result.camera->sigma;
  const PinholeCamera& c = result.model.camera;
  const double estimated[] = {c.fx, c.fy, c.cx, c.cy, c.distortion[0], c.distortion[1]};
  const double true_value[] = {truth.camera.fx, truth.camera.fy, truth.camera.cx, truth.camera.cy,
                               truth.camera.distortion[0], truth.camera.distortion[1]};
  for (std::size_t i = 0; i < 6; ++i) {
    std::cout << "intrinsic " << i << ": " << estimated[i] - true_value[i] << " (" << (estimated[i] - true_value[i]) / sigma[i]
              << " sigma)\n";
    EXPECT_LT(std::abs(estimated[i] - true_value[i]), 4 * sigma[i]) << "intrinsic " << i;
  }
  EXPECT_LT(expect_axes_within(result, truth, 4.0), 1.5);
}

// Two board stations in one session: after the first sweep the session asks for the board to
// the right (--yes: at once; the sim camera moves its own), finds it by turning pan outward,
// and sweeps it; then a placement (--placements 1: the board nearer), swept from rest. The
// dataset's frames.csv says which frame saw which station, the sim camera's truth.yaml holds
// only the frames kept, and the calibration over all three stations recovers the truth within
// 4 sigma.
TEST_F(PtCalibrateLive, ASecondBoardStationIsFoundAndSwept) {
  const fs::path& dataset = dataset_;
  const fs::path& calib = calib_;
  const ToolRun r =
      session("--camera sim:desk --pan-frames 7 --tilt-frames 5 --mixed-frames 0 --stations 2 --placements 1 --yes");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("place the board for station 1 to the right"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("station 1: pan"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("place the board for station 2 nearer, at about 0.50 of its first distance"), std::string::npos)
      << r.err;
  // Progress and prompts on stderr, the summary alone on stdout (issue 30).
  EXPECT_EQ(r.out.find("pt_calibrate: frame "), std::string::npos) << r.out;
  const io::Dataset saved = io::read_dataset(dataset);
  ASSERT_EQ(saved.frames.size(), 39u);  // three stations of 1 + 7 + 5 frames
  for (std::size_t k = 0; k < saved.frames.size(); ++k) EXPECT_EQ(saved.frames[k].station, int(k / 13)) << k;
  EXPECT_EQ(saved.frames[26].pan_us, saved.frames[0].pan_us);  // the placement's sweep starts at rest
  EXPECT_EQ(saved.frames[26].tilt_us, saved.frames[0].tilt_us);
  // The second station reaches past the first's pan range.
  std::array<double, 3> highest{0.0, 0.0, 0.0};
  for (const io::DatasetFrame& f : saved.frames) highest[std::size_t(f.station)] = std::max(highest[std::size_t(f.station)], f.pan_us);
  EXPECT_GT(highest[1], highest[0] + 100.0);
  const std::string truth_text = testing::slurp(dataset / "truth.yaml");
  std::size_t true_frames = 0;
  for (std::size_t at = truth_text.find("{frame: "); at != std::string::npos; at = truth_text.find("{frame: ", at + 1)) ++true_frames;
  EXPECT_EQ(true_frames, saved.frames.size());
  const io::Calibration result = io::read_calibration(calib);
  expect_axes_within(result, io::read_calibration(dataset / "truth.yaml").model, 4.0);
}

// Ctrl-C in a session: pt_calibrate stops before its next move, says what the dataset keeps and
// how to go on, exits 130 and writes no calibration; the same command with --resume keeps
// those frames, captures the rest and calibrates; a used --save-dataset is refused without
// --resume or --overwrite, and --overwrite starts again.
TEST_F(PtCalibrateLive, CtrlCKeepsTheFramesSoFarAndResumeFinishesTheSession) {
  const std::string options = "--camera sim:desk --pan-frames 7 --tilt-frames 6 --mixed-frames 0";
  const fs::path out = dir_.path() / "stopped-stdout.txt";
  const fs::path err = dir_.path() / "stopped-stderr.txt";
  const fs::path code = dir_.path() / "stopped-code.txt";
  // In the background (a shell ignores SIGINT there, which pt_calibrate's own handler
  // overrides); interrupted once frames.csv holds 4 frames.
  const std::string command = "(" + std::string(PT_CALIBRATE_PATH) + " --device " + board_.port().string() +
                              " --save-dataset " + dataset_.string() + " --out " + calib_.string() + " --settle 0 " +
                              options + " >" + out.string() + " 2>" + err.string() + " </dev/null & pid=$!; n=0; " +
                              "while [ \"$n\" -lt 5 ] && kill -0 $pid 2>/dev/null; do n=$(cat " +
                              (dataset_ / "frames.csv").string() + " 2>/dev/null | wc -l); sleep 0.02; done; " +
                              "kill -INT $pid; wait $pid; echo $? >" + code.string() + ")";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const std::string stderr_text = testing::slurp(err);
  EXPECT_EQ(testing::slurp(code), "130\n") << stderr_text;
  EXPECT_NE(stderr_text.find("pt_calibrate: interrupted: the session was stopped; " + dataset_.string() + " keeps the "),
            std::string::npos)
      << stderr_text;
  EXPECT_NE(stderr_text.find("--resume to continue the session"), std::string::npos) << stderr_text;
  EXPECT_FALSE(fs::exists(calib_));
  const std::size_t kept = io::read_dataset(dataset_, {false, true}).frames.size();
  ASSERT_GE(kept, 4u);
  ASSERT_LT(kept, 14u);

  const ToolRun again = session(options);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("--overwrite to replace the dataset in it, or --resume"), std::string::npos) << again.err;
  const ToolRun resumed = session(options + " --resume");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("and kept " + std::to_string(kept) + " from the interrupted session"), std::string::npos)
      << resumed.err;
  EXPECT_EQ(io::read_dataset(dataset_).frames.size(), 14u);
  EXPECT_TRUE(fs::exists(calib_));
  const ToolRun replaced = session(options + " --overwrite");
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_EQ(replaced.err.find("kept"), std::string::npos) << replaced.err;
  EXPECT_EQ(io::read_dataset(dataset_).frames.size(), 14u);
}

// Without a board: refused before one is opened, or (no such port) the board's problem.
TEST(PtCalibrateLiveInput, BadInputExitsTwoAndABoardProblemFour) {
  testing::TempDir dir;
  const auto calibrate = [&](const std::string& arguments) {
    return run_tool(PT_CALIBRATE_PATH, arguments + " --out " + (dir.path() / "c.yaml").string(), dir.path());
  };
  const ToolRun no_camera = calibrate("--device /dev/null --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(no_camera.exit_code, 2);
  EXPECT_NE(no_camera.err.find("needs --camera and --save-dataset"), std::string::npos) << no_camera.err;
  const ToolRun stray = calibrate("--dataset x --resume");
  EXPECT_EQ(stray.exit_code, 2);
  EXPECT_NE(stray.err.find("--resume is for a live session's --save-dataset"), std::string::npos) << stray.err;
  const ToolRun both = calibrate("--dataset x --device /dev/null --camera sim:paper --save-dataset y");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  const ToolRun preset = calibrate("--device /dev/null --camera sim:attic --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(preset.exit_code, 2);
  EXPECT_NE(preset.err.find("unknown preset 'attic'"), std::string::npos) << preset.err;
  const ToolRun webcam = calibrate("--device /dev/null --camera 7 --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(webcam.exit_code, 2);
  EXPECT_NE(webcam.err.find("--camera 7"), std::string::npos) << webcam.err;
  // pantilt's message alone: OpenCV's backends are quiet while it opens (issue 30).
  EXPECT_EQ(webcam.err.find("WARN"), std::string::npos) << webcam.err;
  EXPECT_EQ(std::count(webcam.err.begin(), webcam.err.end(), '\n'), 1) << webcam.err;
  const ToolRun absent = calibrate("--device " + (dir.path() / "nothing").string() + " --camera sim:paper --save-dataset " +
                                   (dir.path() / "d").string());
  EXPECT_EQ(absent.exit_code, 4);
  EXPECT_NE(absent.err.find("no such port"), std::string::npos) << absent.err;
  EXPECT_FALSE(fs::exists(dir.path() / "c.yaml"));
  EXPECT_FALSE(fs::exists(dir.path() / "d"));
  // Refused before the board is touched (opening it resets it): a --save-dataset in use, and
  // counts no session can sweep. The port does not exist: its error would come first otherwise.
  fs::create_directory(dir.path() / "used");
  std::ofstream(dir.path() / "used" / "frames.csv") << "frame,pan_us,tilt_us,color,depth\n";
  const ToolRun used = calibrate("--device " + (dir.path() / "nothing").string() + " --camera sim:paper --save-dataset " +
                                 (dir.path() / "used").string());
  EXPECT_EQ(used.exit_code, 2);
  EXPECT_NE(used.err.find("used: exists and is not an empty directory; choose a new --save-dataset"), std::string::npos)
      << used.err;
  const ToolRun counts = calibrate("--device " + (dir.path() / "nothing").string() +
                                   " --camera sim:paper --tilt-frames 100000000 --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(counts.exit_code, 2);
  EXPECT_NE(counts.err.find("--pan-frames and --tilt-frames must be 5..1000"), std::string::npos) << counts.err;
}

// The board unplugged mid-sweep (pt_fwsim killed): a device error (exit 4) however the sweep
// notices it (the link, or the sim camera's pulse widths going stale), naming where the frames
// so far are.
TEST_F(PtCalibrateLive, ABoardThatDiesMidSweepExitsFourAndNamesThePartialDataset) {
  ToolRun r;
  std::thread sweep([&] { r = session("--camera sim:paper --yes"); });
  const fs::path frames = dataset_ / "frames.csv";
  for (int i = 0; i < 3000; ++i) {
    std::ifstream file(frames);
    const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (std::count(text.begin(), text.end(), '\n') > 4) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  board_.stop();
  sweep.join();
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_NE(r.err.find("the frames captured before are in " + dataset_.string()), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(calib_));
}

}  // namespace
}  // namespace pantilt
