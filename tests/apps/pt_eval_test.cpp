// pt_eval end to end: run as a user runs it; the table, CSV and chart it writes; bad input
// exits 2 with a message naming what was wrong.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

using testing::run_tool;
using testing::slurp;
using testing::ToolRun;

namespace fs = std::filesystem;

class PtEval : public ::testing::Test {
 protected:
  ToolRun run(const std::string& arguments) const { return run_tool(PT_EVAL_PATH, arguments, dir_.path()); }
  testing::TempDir dir_;
};

TEST_F(PtEval, PrintsTheTableAndWritesCsvAndChart) {
  const fs::path out = dir_.path() / "eval";
  const ToolRun r = run("--preset paper --preset desk --seeds 2 --methods ideal,pantilt --out-dir " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Targeting on `paper` (RGB-D): 70 targets x 2 seeds"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("Targeting on `desk` (RGB only, 3D by PnP): 54 targets x 2 seeds"), std::string::npos);
  EXPECT_NE(r.out.find("| ideal |"), std::string::npos);
  EXPECT_EQ(r.out.find("| oracle |"), std::string::npos);  // only the methods asked for
  // pantilt predicts each aim's error; the table's note compares it with the observed.
  EXPECT_NE(r.out.find("pantilt's predicted 1-sigma errors against the observed"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("ideal's predicted"), std::string::npos);
  EXPECT_NE(r.out.find(slurp(out / "paper.md")), std::string::npos);
  std::istringstream csv(slurp(out / "desk.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line,
            "preset,method,seed,targets,failed,rmse_px,mae_x_px,mae_y_px,rmse_mm,mae_x_mm,mae_y_mm,mae_z_mm,target_set,stations,"
            "across_rmse_mm,predicted_mm,predicted_px");
  int runs = 0;
  while (std::getline(csv, line)) {
    EXPECT_EQ(line.rfind("desk,", 0), 0u) << line;
    ++runs;
  }
  EXPECT_EQ(runs, 4);  // 2 seeds x 2 methods
  const cv::Mat chart = cv::imread((out / "paper.png").string());
  EXPECT_FALSE(chart.empty());
}

TEST_F(PtEval, EvaluatesADatasetWithItsTruth) {
  const fs::path dataset = dir_.path() / "rig7";
  const ToolRun sim = run_tool(PT_SIM_PATH, "--preset random --seed 7 --no-images --out " + dataset.string(), dir_.path());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  const ToolRun r = run("--dataset " + dataset.string() + " --seeds 2 --out-dir " + (dir_.path() / "eval").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("Targeting on `" + dataset.string() + "` (RGB-D)"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_.path() / "eval" / "rig7.png"));
  const ToolRun none = run("--dataset " + (dir_.path() / "nothing").string());
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("truth.yaml: no such file"), std::string::npos) << none.err;
}

TEST_F(PtEval, BadInputExitsTwoNamingIt) {
  const std::pair<const char*, const char*> cases[] = {
      {"--methods ideal,spcm", "unknown method 'spcm'"},
      {"--preset attic", "unknown preset 'attic'"},
      {"--seeds 0", "--seeds must be at least 1"},
      {"--pixel 3", "--pixel"},
      {"--targets everywhere", "unknown target set 'everywhere': use board, wide or full"},
      {"--stations -2", "--stations must be at least 1"},
      {"--methods pantilt,pantilt --seeds 1", "--methods names pantilt twice"},
      {"--pixel -100,-100 --seeds 1", "--pixel -100,-100 lies outside preset paper's 1920 x 1080 image"},
      {"--stations 7 --seeds 1", "station 5 (the board turned"},
      {"--first-seed -1", "must be 0 or more, not -1"},
      // Issue 30: misspelt values and options get "did you mean".
      {"--methods ideal,pantlit", "unknown method 'pantlit' (did you mean 'pantilt'?)"},
      {"--preset papr", "unknown preset 'papr' (did you mean 'paper'?)"},
      {"--targets ful", "unknown target set 'ful' (did you mean 'full'?)"},
      {"--seds 1", "unknown option --seds: did you mean --seeds?"},
      {"--servos s-shape", "--servos: the servos' shape must be preset, straight or s-shaped, not 's-shape' (did you mean 's-shaped'?)"},
  };
  for (const auto& [arguments, message] : cases) {
    const ToolRun r = run(arguments);
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_NE(r.err.find(message), std::string::npos) << arguments << ": " << r.err;
  }
}

// Points over the working range, several stations, straight servos: the table says which.
TEST_F(PtEval, AimsAtPointsOverTheWorkingRangeWithStations) {
  const ToolRun r = run("--preset paper --seeds 1 --targets full --stations 3 --straight-servos --methods pantilt-line,oracle");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("60 targets x 1 seed (points over the working range; 3 board stations; straight servos)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("| pantilt-line |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RMSE mm / oracle"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace pantilt

namespace pantilt {
namespace {

// pt_check's refusals, before and at the board: exit 2 for what the user typed or named, 4 for a
// board that is not there; nothing written.
TEST(PtCheck, BadInputExitsTwoAndAMissingBoardFour) {
  testing::TempDir dir;
  const auto check = [&](const std::string& arguments) { return testing::run_tool(PT_CHECK_PATH, arguments, dir.path()); };
  testing::ToolRun r = check("--calib c.yaml --camera sim:paper");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--device is required"), std::string::npos) << r.err;
  r = check("--calib " + (dir.path() / "none.yaml").string() + " --device /dev/null --camera sim:paper");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("none.yaml"), std::string::npos) << r.err;
  ASSERT_EQ(testing::run_tool(PT_SIM_PATH, "--preset paper --no-images --out " + (dir.path() / "ds").string(), dir.path()).exit_code, 0);
  const std::string calib = (dir.path() / "ds" / "truth.yaml").string();
  r = check("--calib " + calib + " --device /dev/null --camera sim:paper --looks 0 --correct");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--looks must be 1..100"), std::string::npos) << r.err;
  r = check("--calib " + calib + " --device /dev/null --camera sim:desk");
  EXPECT_EQ(r.exit_code, 2);  // the desk camera's images are not the paper calibration's
  EXPECT_NE(r.err.find("is this the camera it calibrated?"), std::string::npos) << r.err;
  r = check("--calib " + calib + " --device " + (dir.path() / "no-board").string() + " --camera sim:paper --out " +
            (dir.path() / "out").string());
  EXPECT_EQ(r.exit_code, 4) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out"));
}

}  // namespace
}  // namespace pantilt
