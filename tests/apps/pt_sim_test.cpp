// pt_sim end to end: run as a user runs it; the dataset it writes reads back; same seed, same
// bytes; bad input exits 2 and leaves nothing behind.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <fstream>
#include <sstream>

#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/scenario.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

using testing::run_tool;
using testing::slurp;
using testing::ToolRun;

namespace fs = std::filesystem;

class PtSim : public ::testing::Test {
 protected:
  ToolRun run(const std::string& arguments) const { return run_tool(PT_SIM_PATH, arguments, dir_.path()); }
  testing::TempDir dir_;
};

TEST_F(PtSim, WritesAReadableDatasetWithItsTruth) {
  const fs::path out = dir_.path() / "paper";
  const ToolRun r = run("--preset paper --seed 3 --no-images --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("39 frames of 10 x 7 corners"), std::string::npos) << r.out;
  EXPECT_TRUE(r.err.empty()) << "no progress line when stderr is not a terminal: " << r.err;
  const io::Dataset dataset = io::read_dataset(out);
  EXPECT_EQ(dataset.frames.size(), 39u);
  EXPECT_EQ(dataset.corners.size(), 39u * 70u);
  EXPECT_EQ(dataset.rest_frame, 0);
  // truth.yaml is a calibration file: the paper's axes with the true (+3 %) pan gain.
  const PanTiltModel truth = io::read_calibration(out / "truth.yaml").model;
  const sim::Scenario scenario = sim::paper_scenario(3);
  EXPECT_NEAR((truth.pan_axis.direction() - scenario.truth.pan_axis.direction()).norm(), 0.0, 1e-15);
  EXPECT_NEAR(truth.pan_servo.gain_rad_per_us() / dataset.rig.pan_servo.gain_rad_per_us(), 1.03, 1e-12);
}

TEST_F(PtSim, SameSeedSameBytes) {
  for (const char* name : {"a", "b"}) {
    ASSERT_EQ(run(std::string("--preset random --seed 11 --no-images --out ") + (dir_.path() / name).string()).exit_code, 0);
  }
  for (const char* file : {"rig.yaml", "frames.csv", "corners.csv", "truth.yaml"}) {
    EXPECT_EQ(slurp(dir_.path() / "a" / file), slurp(dir_.path() / "b" / file)) << file;
  }
}

TEST_F(PtSim, OverridesReachTheDataset) {
  const fs::path out = dir_.path() / "desk";
  ASSERT_EQ(run("--preset desk --no-images --pan-frames 7 --tilt-frames 6 --pan-gain-error-pct -5 --out " + out.string()).exit_code, 0);
  const io::Dataset dataset = io::read_dataset(out);
  EXPECT_EQ(dataset.frames.size(), 14u);
  EXPECT_TRUE(dataset.frames[1].depth.empty());
  const PanTiltModel truth = io::read_calibration(out / "truth.yaml").model;
  EXPECT_NEAR(truth.pan_servo.gain_rad_per_us() / dataset.rig.pan_servo.gain_rad_per_us(), 0.95, 1e-12);
}

// Issue 33: a webcam nobody calibrated. rig.yaml gives the image size only, the random lens is
// in truth.yaml (and the seed's scenario), and there is no corners.csv (PnP needs the camera).
TEST_F(PtSim, ARandomWebcamWithoutIntrinsicsLeavesTheLensToTheSweep) {
  const fs::path out = dir_.path() / "w";
  const ToolRun r = run("--preset random-webcam --seed 5 --no-intrinsics --pan-frames 3 --tilt-frames 2 --mixed-frames 0 --out " +
                        out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("rig.yaml gives no intrinsics"), std::string::npos) << r.out;
  const std::string rig = slurp(out / "rig.yaml");
  for (const char* key : {"fx:", "cx:", "distortion:"}) EXPECT_EQ(rig.find(key), std::string::npos) << key << "\n" << rig;
  EXPECT_FALSE(fs::exists(out / "corners.csv"));
  const io::Dataset dataset = io::read_dataset(out);
  EXPECT_FALSE(dataset.rig.intrinsics_given);
  EXPECT_EQ(dataset.frames.size(), 6u);
  const PinholeCamera truth = io::read_calibration(out / "truth.yaml").model.camera;
  const PinholeCamera lens = sim::random_webcam_scenario(5).truth.camera;
  EXPECT_DOUBLE_EQ(truth.fx, lens.fx);
  EXPECT_DOUBLE_EQ(truth.distortion[0], lens.distortion[0]);
  EXPECT_NE(lens.fx, sim::random_webcam_scenario(6).truth.camera.fx);
}

TEST_F(PtSim, BadInputExitsTwoAndWritesNothing) {
  std::ofstream(dir_.path() / "taken") << "x";
  fs::create_directory(dir_.path() / "full");
  std::ofstream(dir_.path() / "full" / "keep") << "x";
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--preset garden --out " + (dir_.path() / "g").string(), "garden"},
      {"--preset paper --out " + (dir_.path() / "full").string(), "not an empty directory"},
      {"--preset paper --out " + (dir_.path() / "taken").string(), "not an empty directory"},
      {"--preset paper --pan-frames 1 --out " + (dir_.path() / "p").string(), "--pan-frames must be 2..10000"},
      {"--preset paper --dark-dropout 2 --out " + (dir_.path() / "d").string(), "probability"},
      {"--preset paper --out " + (dir_.path() / "no" / "such" / "dir").string(), "no such directory"},
      {"--out " + (dir_.path() / "x").string(), "--preset is required"},
      {"--preset desk --placements 0.6 --out " + (dir_.path() / "q").string(), "'0.6' must be DISTANCE_FACTOR:TURN_DEG"},
      {"--preset desk --placements 0.6:x --out " + (dir_.path() / "q").string(), "'x' is not a decimal number"},
      {"--preset desk --placements 9:0 --out " + (dir_.path() / "q").string(), "a distance factor must be 0.2..5"},
      {"--preset desk --placements 1:80 --out " + (dir_.path() / "q").string(), "a turn must be within -70..70 deg"},
      {"--preset desk --placements 0.2:0 --out " + (dir_.path() / "q").string(),
       "board placement 1 (0.2 of the distance, turned 0 deg): the board is not wholly in view at rest"},
      // Issue 29: echoed as given; stations beyond the servos' travel refused, not clamped.
      {"--preset desk --placements 1:0:0 --out " + (dir_.path() / "q").string(), "'1:0:0' must be DISTANCE_FACTOR:TURN_DEG"},
      {"--preset paper --no-images --stations 6 --out " + (dir_.path() / "q").string(),
       "cut by the servo's limits 500..2500 us to less than half of station 0's range: --stations 5 at most"},
      {"--preset paper --no-images --tilt-stations 7 --out " + (dir_.path() / "q").string(), "--tilt-stations 6 at most"},
      {"--preset paper --seed -1 --out " + (dir_.path() / "q").string(), "--seed: must be 0 or more, not -1"},
      // Issue 30: misspelt values get "did you mean".
      {"--preset dsk --out " + (dir_.path() / "q").string(),
       "--preset: must be paper, desk, webcam, random or random-webcam, not 'dsk' (did you mean 'desk'?)"},
      {"--preset desk --depth-noise knect --out " + (dir_.path() / "q").string(), "not 'knect' (did you mean 'kinect'?)"},
      {"--preset desk --ot " + (dir_.path() / "q").string(), "unknown option --ot: did you mean --out?"},
      {"--preset random-webcam --no-intrinsics --no-images --out " + (dir_.path() / "q").string(),
       "a dataset without intrinsics and without depth needs its images"},
  };
  for (const auto& [arguments, expected] : cases) {
    const ToolRun r = run(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_NE(r.err.find(expected), std::string::npos) << arguments << ":\n" << r.err;
  }
  for (const char* name : {"g", "p", "d", "x", "q"}) EXPECT_FALSE(fs::exists(dir_.path() / name)) << name;
  EXPECT_EQ(slurp(dir_.path() / "full" / "keep"), "x");
}

// Issue 29: a pt_sim killed mid-write leaves DIR.partial-PID; the next write of DIR removes
// it (its process is gone), and leaves a running writer's alone.
TEST_F(PtSim, APartialDirectoryOfAKilledRunIsRemovedByTheNext) {
  const fs::path out = dir_.path() / "data";
  fs::create_directories(dir_.path() / "data.partial-999999999" / "color");
  fs::create_directories(dir_.path() / "data.partial-1");  // init: running
  const ToolRun r = run("--preset paper --no-images --out " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir_.path() / "data.partial-999999999"));
  EXPECT_TRUE(fs::exists(dir_.path() / "data.partial-1"));
}

TEST_F(PtSim, HelpListsEveryOption) {
  const ToolRun r = run("--help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--preset", "--seed", "--out", "--no-images", "--threads", "--pan-frames", "--tilt-frames",
                             "--noise-free", "--pixel-sigma", "--no-depth-noise", "--no-flying-pixels", "--integer-depth",
                             "--holes", "--dark-dropout", "--placements", "--stations", "--image-noise", "--blur", "--pan-gain-error-pct",
                             "--tilt-gain-error-pct", "--backlash-us", "--deadband-us", "--jitter-us"}) {
    EXPECT_NE(r.out.find(option), std::string::npos) << option;
  }
}

}  // namespace
}  // namespace pantilt
