// pt_track as a user runs it: on the synthetic rig with a simulated clock (--sim), and through the
// real firmware under pt_fwsim with a user's detections on stdin and with the rendered target.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "support/fwsim_process.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

namespace fs = std::filesystem;
using testing::run_tool;
using testing::ToolRun;

/// A log's rows by controller: each row's fields by the header's names.
std::map<std::string, std::vector<std::map<std::string, std::string>>> read_log(const fs::path& path) {
  std::ifstream file(path);
  std::string line;
  std::getline(file, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  std::map<std::string, std::vector<std::map<std::string, std::string>>> rows;
  while (std::getline(file, line)) {
    std::stringstream fields(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string field; std::getline(fields, field, ',') && k < names.size(); ++k) row[names[k]] = field;
    rows[row["controller"]].push_back(row);
  }
  return rows;
}

/// The RMS of a numeric column over rows whose now_s is at least `from_s` after the first's.
double rms_after(const std::vector<std::map<std::string, std::string>>& rows, const std::string& column, double from_s) {
  double sum = 0.0;
  int n = 0;
  const double start_s = std::stod(rows.front().at("now_s"));
  for (const auto& row : rows) {
    if (std::stod(row.at("now_s")) - start_s < from_s) continue;
    const double v = std::stod(row.at(column));
    sum += std::isfinite(v) ? v * v : 1e6;
    ++n;
  }
  return std::sqrt(sum / std::max(n, 1));
}

class PtTrack : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(run_tool(PT_SIM_PATH, "--preset desk --no-images --out " + (dir_.path() / "ds").string(), dir_.path()).exit_code, 0);
  }
  ToolRun track(const std::string& arguments, const fs::path& in = "/dev/null") const {
    return run_tool(PT_TRACK_PATH, "--calib " + calib_.string() + " " + arguments, dir_.path(), in);
  }
  testing::TempDir dir_;
  const fs::path calib_ = dir_.path() / "ds" / "truth.yaml";
};

// The demo's comparison: the same simulated target for both controllers, the log's true error.
TEST_F(PtTrack, OnTheSyntheticRigTheTrackerFollowsCloserThanThePid) {
  const fs::path log = dir_.path() / "track.csv", plot = dir_.path() / "track.png";
  const ToolRun r = track("--sim desk --motion sinusoid:10 --seconds 3 --controller both --log " + log.string() + " --plot " +
                          plot.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("pantilt: 90 frames in 3.0 s"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("pt_track: pantilt 1 s:"), std::string::npos) << r.err;  // progress each second
  const auto rows = read_log(log);
  ASSERT_EQ(rows.count("pantilt"), 1u);
  ASSERT_EQ(rows.count("pid"), 1u);
  const double ours = rms_after(rows.at("pantilt"), "true_error_px", 1.5), pid = rms_after(rows.at("pid"), "true_error_px", 1.5);
  std::printf("a 10 deg sinusoid on sim desk: tracker %.2f px rms, PID %.2f px\n", ours, pid);
  EXPECT_LT(ours, 6.0);  // the desk rig's floor at full size: its servos settle within ~2.6 px
  EXPECT_LT(ours, 0.8 * pid);  // bench_tracking measures it over seeds: 0.45x at half size
  const std::string png = testing::slurp(plot);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

// An ArUco marker on the synthetic rig (OpenCV's aruco module: Debian's libopencv-dev has it).
TEST_F(PtTrack, FollowsAnArucoMarkerOnTheSyntheticRig) {
  const fs::path log = dir_.path() / "marker.csv";
  const ToolRun r = track("--sim desk --target aruco:3 --diameter 0.2 --motion constant:10 --seconds 3 --log " + log.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("target seen in 90 (100 %)"), std::string::npos) << r.out;
  EXPECT_LT(rms_after(read_log(log).at("pantilt"), "true_error_px", 2.0), 6.0);
}

TEST_F(PtTrack, BadInputExitsTwoAndSaysWhy) {
  ToolRun r = track("--seconds 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("give --device PORT"), std::string::npos) << r.err;
  r = track("--device /dev/null --camera 0 --controller both");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--controller both runs the synthetic rig twice"), std::string::npos) << r.err;
  r = track("--sim paper --seconds 1");
  EXPECT_EQ(r.exit_code, 2);  // the desk calibration on the paper rig's images
  EXPECT_NE(r.err.find("is this the rig it calibrated?"), std::string::npos) << r.err;
  r = track("--sim desk --motion zigzag");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("choose still, step"), std::string::npos) << r.err;
  r = track("--sim desk --target aruco:x");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--target"), std::string::npos) << r.err;
  r = track("--sim desk --target aruco --dictionary 7X7");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("use 4X4_50"), std::string::npos) << r.err;
  r = track("--sim desk --pid 1,2");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--pid"), std::string::npos) << r.err;
}

// Through the real firmware: a user's detector on stdin (JSON lines), a bad line named, the
// rendered target in real time, and the latency tool.
class PtTrackLive : public PtTrack {
 protected:
  testing::FwsimProcess board_{dir_.path(), PT_FWSIM_PATH, PT_FIRMWARE_ELF};
};

TEST_F(PtTrackLive, FollowsAUsersDetectionsAndTheRenderedTargetThroughTheFirmware) {
  ASSERT_TRUE(fs::exists(board_.port()));
  const std::string device = "--device " + board_.port().string();
  // 40 frames of a target 120 px right of the centre at 2 m, then 5 frames not seen.
  const fs::path lines = dir_.path() / "detections.jsonl";
  {
    std::ofstream out(lines);
    for (int k = 0; k < 40; ++k) out << "{\"u\": " << 639.5 + 120 << ", \"v\": 359.5, \"range_m\": 2.0}\n";
    for (int k = 0; k < 5; ++k) out << "{}\n";
  }
  const fs::path log = dir_.path() / "json.csv";
  ToolRun r = track(device + " --target json --seconds 30 --log " + log.string(), lines);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.err.find("the detections on stdin ended"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("45 frames"), std::string::npos) << r.out;
  const auto rows = read_log(log).at("pantilt");
  ASSERT_EQ(rows.size(), 45u);
  EXPECT_EQ(rows.front().at("moved"), "1");  // the first detection is aimed at
  EXPECT_EQ(rows.back().at("seen"), "0");
  {
    std::ofstream out(lines);
    out << "{\"u\": 700, \"v\": 300}\n{\"u\": 700, \"v\": 300}\n{\"u\": 700, \"v\": 300, \"range\": 2}\n";
  }
  r = track(device + " --target json", lines);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("stdin:3: unknown field \"range\""), std::string::npos) << r.err;

  // The rendered target beside pt_fwsim, in real time (the latency as --measure-latency finds it
  // through the simulated board: the link, the firmware's next PWM frame, pt_fwsim's widths).
  r = track(device + " --camera simtarget:desk --motion still --measure-latency");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::size_t at = r.out.find("exposed ");
  ASSERT_NE(at, std::string::npos) << r.out;
  const double latency_ms = std::stod(r.out.substr(at + 8));
  EXPECT_GT(latency_ms, 0.0);
  EXPECT_LT(latency_ms, 250.0);
  const fs::path live = dir_.path() / "live.csv";
  // As a user would: the latency measured, the firmware moving a servo at once (no slew limit set:
  // the sim servo jumps at the next PWM frame), the latency varying with pt_fwsim's real-time pacing.
  r = track(device + " --camera simtarget:desk --motion sinusoid:5 --seconds 3 --slew 100000 --latency-sigma 0.02 " +
            "--command-latency " + std::to_string(latency_ms / 1e3) + " --log " + live.string());
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const double error = rms_after(read_log(live).at("pantilt"), "true_error_px", 1.5);
  std::printf("sinusoid 5 deg through pt_fwsim: %.2f px rms (latency measured %.0f ms)\n", error, latency_ms);
  // What this run shows is that the loop closes through the firmware in real time: its accuracy is
  // the machine's pacing (~4 px on an idle machine, 15.6 px once in CI beside other tests), which the
  // --sim tests above measure on a simulated clock. A rig held still would leave the 5 deg swing at
  // the desk's fx 905 px: 905 tan(5 deg) / sqrt(2) = 56 px rms.
  const double held_still_px = 905.0 * std::tan(5.0 * M_PI / 180.0) / std::sqrt(2.0);
  EXPECT_LT(error, 0.5 * held_still_px);
}

}  // namespace
}  // namespace pantilt
