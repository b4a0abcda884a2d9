// The live calibration loop on one machine: pt_fwsim (the real firmware ELF on simavr, behind a
// pty) and pt_calibrate --device with the sim:paper camera, which renders the paper rig at the
// pose the board's measured pulse widths imply. The calibration it makes recovers the truth
// within its sigmas; the dataset it saved calibrates again offline to the same numbers; its
// errors exit 2 (input) and 4 (the board) with the reason.
#include <gtest/gtest.h>

#include <cmath>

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

TEST(PtCalibrateLive, TheSimulatedRigCalibratesItselfThroughTheSimulatedBoard) {
  testing::TempDir dir;
  const testing::FwsimProcess board(dir.path(), PT_FWSIM_PATH, PT_FIRMWARE_ELF);
  ASSERT_TRUE(fs::exists(board.port()));
  const fs::path dataset = dir.path() / "session";
  const fs::path calib = dir.path() / "calib.yaml";
  const ToolRun r = run_tool(PT_CALIBRATE_PATH,
                             "--device " + board.port().string() + " --camera sim:paper --save-dataset " +
                                 dataset.string() + " --out " + calib.string() + " --settle 0",
                             dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("live session: pantilt-fw"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(from the rest frame)"), std::string::npos) << r.out;
  // 1 + 25 + 11 frames of the cross and 8 diagonal poses.
  EXPECT_NE(r.out.find("captured 45 frames, the board seen in 45"), std::string::npos) << r.out;

  const io::Dataset saved = io::read_dataset(dataset);
  EXPECT_EQ(saved.frames.size(), 45u);
  EXPECT_EQ(saved.rest_frame, 0);
  const io::Calibration result = io::read_calibration(calib);
  const PanTiltModel truth = sim::true_calibration(sim::paper_scenario(1));
  // The sim camera's truth is saved with the dataset, as pt_sim saves it.
  // (to the last bits: the axis is canonicalised again when read)
  EXPECT_EIGEN_NEAR(io::read_calibration(dataset / "truth.yaml").model.pan_axis.point(), truth.pan_axis.point(), 1e-15);
  ASSERT_TRUE(result.pan && result.tilt);
  // 4 sigma: a test that fails one run in ~15,000 per quantity by chance.
  for (const auto& [estimated, true_axis, estimate] :
       {std::tuple{&result.model.pan_axis, &truth.pan_axis, &*result.pan},
        std::tuple{&result.model.tilt_axis, &truth.tilt_axis, &*result.tilt}}) {
    const double direction_deg = rad_to_deg(std::acos(std::min(1.0, estimated->direction().dot(true_axis->direction()))));
    EXPECT_LT(direction_deg, 4 * estimate->sigma_direction_deg);
    EXPECT_LT((estimated->point() - true_axis->point()).norm() * 1e3, 4 * estimate->sigma_point_mm);
  }
  EXPECT_LT(std::abs(result.model.pan_servo.gain_rad_per_us() / truth.pan_servo.gain_rad_per_us() - 1) * 100,
            4 * result.pan->sigma_gain_pct);
  EXPECT_LT(std::abs(result.model.tilt_servo.gain_rad_per_us() / truth.tilt_servo.gain_rad_per_us() - 1) * 100,
            4 * result.tilt->sigma_gain_pct);
  // The preset's servos have 3 us of backlash; the session's sweep shows it both ways.
  EXPECT_NEAR(result.model.pan_servo.backlash_us(), 3.0, 1.5);

  // Offline again from what the session saved: the same calibration.
  const fs::path again = dir.path() / "again.yaml";
  const ToolRun offline = run_tool(PT_CALIBRATE_PATH, "--dataset " + dataset.string() + " --out " + again.string(), dir.path());
  ASSERT_EQ(offline.exit_code, 0) << offline.err;
  EXPECT_EQ(io::read_calibration(again).model.pan_axis.point(), result.model.pan_axis.point());
}

TEST(PtCalibrateLive, BadInputExitsTwoAndABoardProblemFour) {
  testing::TempDir dir;
  const auto calibrate = [&](const std::string& arguments) {
    return run_tool(PT_CALIBRATE_PATH, arguments + " --out " + (dir.path() / "c.yaml").string(), dir.path());
  };
  const ToolRun no_camera = calibrate("--device /dev/null --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(no_camera.exit_code, 2);
  EXPECT_NE(no_camera.err.find("needs --camera and --save-dataset"), std::string::npos) << no_camera.err;
  const ToolRun both = calibrate("--dataset x --device /dev/null --camera sim:paper --save-dataset y");
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_NE(both.err.find("exclude each other"), std::string::npos) << both.err;
  const ToolRun preset = calibrate("--device /dev/null --camera sim:attic --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(preset.exit_code, 2);
  EXPECT_NE(preset.err.find("unknown preset 'attic'"), std::string::npos) << preset.err;
  const ToolRun webcam = calibrate("--device /dev/null --camera 7 --save-dataset " + (dir.path() / "d").string());
  EXPECT_EQ(webcam.exit_code, 2);
  EXPECT_NE(webcam.err.find("--camera 7"), std::string::npos) << webcam.err;
  const ToolRun absent = calibrate("--device " + (dir.path() / "nothing").string() + " --camera sim:paper --save-dataset " +
                                   (dir.path() / "d").string());
  EXPECT_EQ(absent.exit_code, 4);
  EXPECT_NE(absent.err.find("no such port"), std::string::npos) << absent.err;
  EXPECT_FALSE(fs::exists(dir.path() / "c.yaml"));
  EXPECT_FALSE(fs::exists(dir.path() / "d"));
}

}  // namespace
}  // namespace pantilt
