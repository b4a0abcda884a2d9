// The live session (pantilt::capture) against a scripted board and a camera that renders the
// synthetic rig at the commanded pulses: the order of the moves, the dataset it writes as it
// goes, the automatic ranges against the rig's true visibility, and the errors.
#include "pantilt/capture/session.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "pantilt/core/error.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/render.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::capture {
namespace {

namespace fs = std::filesystem;

/// A board that does what it is told at once, within the firmware's default limits.
class ScriptedLink : public device::ServoLink {
 public:
  void move(double pan_us, double tilt_us) override {
    if (pan_us < 600 || pan_us > 2400 || tilt_us < 600 || tilt_us > 2400) throw device::DeviceError("refused");
    moves.emplace_back(quantise_pulse_us(pan_us), quantise_pulse_us(tilt_us));
  }
  device::ServoStatus status() override {
    device::ServoStatus s;
    s.pan_us = s.target_pan_us = moves.empty() ? 1500 : moves.back().first;
    s.tilt_us = s.target_tilt_us = moves.empty() ? 1500 : moves.back().second;
    s.settled = s.attached = true;
    return s;
  }
  device::ServoLimits limits() override { return {600, 2400, 600, 2400}; }
  device::ServoStatus wait_until_settled(double) override { return status(); }
  std::string firmware() const override { return "scripted"; }
  std::vector<std::pair<double, double>> moves;
};

/// The synthetic rig seen at the pulses last commanded on `link` (its true servos moving it).
class RenderingCamera : public Camera {
 public:
  RenderingCamera(const sim::Scenario& s, const ScriptedLink& link)
      : scenario_(s), link_(link), rig_(s, sim::kLiveServoStream), rays_(s.truth.camera) {}
  CapturedFrame grab() override {
    const auto [pan, tilt] = link_.moves.back();
    const sim::FrameObservation seen =
        sim::observe_frame(scenario_, frames_++, pan, tilt, rig_.move_to(pan, tilt), sim::kLiveCornerStream);
    const sim::RenderedFrame r = sim::render_frame(scenario_, seen, rays_);
    return {r.color, r.depth};
  }
  bool has_depth() const override { return scenario_.sensor.has_depth; }
  std::string description() const override { return "rendering"; }

 private:
  sim::Scenario scenario_;
  const ScriptedLink& link_;
  sim::SimulatedRig rig_;
  sim::RayMap rays_;
  int frames_ = 0;
};

TEST(Session, SweepsInThePlannedOrderAndWritesTheDatasetAsItGoes) {
  const sim::Scenario s = sim::desk_scenario(2);
  const io::DatasetRig rig = sim::dataset_rig(s);
  ScriptedLink link;
  RenderingCamera camera(s, link);
  testing::TempDir dir;
  SessionOptions options;
  options.settle_s = 0.0;
  options.pan_frames = 9;
  options.tilt_frames = 5;
  std::vector<std::string> lines;
  options.log = [&lines](const std::string& line) { lines.push_back(line); };
  const SessionResult result = run_session(link, camera, rig, dir.path() / "live", options);

  // The moves: the plan for the ranges chosen, then back to rest.
  std::vector<std::pair<double, double>> expected =
      sweep_plan(rig.servo.pan_rest_us, rig.servo.tilt_rest_us, result.pan, result.tilt);
  expected.emplace_back(rig.servo.pan_rest_us, rig.servo.tilt_rest_us);
  EXPECT_EQ(link.moves, expected);
  EXPECT_EQ(result.frames, 15);
  EXPECT_EQ(result.frames_with_board, 15);
  EXPECT_EQ(lines.size(), 16u);  // a line per frame and the sweep's ranges

  // The automatic ranges keep the whole board in view (the truth's furthest visible pulses,
  // which the synthetic sweep uses, bound them) without being timid.
  const std::vector<std::pair<double, double>> visible = sim::sweep_pulses(s);
  const double pan_low = visible[1].first;
  const double pan_high = visible[std::size_t(s.pan_frames)].first;
  EXPECT_GE(result.pan.low_us, pan_low);
  EXPECT_LE(result.pan.high_us, pan_high);
  EXPECT_GT(result.pan.high_us - result.pan.low_us, 0.6 * (pan_high - pan_low));

  // The dataset reads back with every image, in the order captured.
  const io::Dataset dataset = io::read_dataset(dir.path() / "live");
  ASSERT_EQ(dataset.frames.size(), 15u);
  EXPECT_EQ(dataset.rest_frame, 0);
  for (std::size_t k = 0; k < dataset.frames.size(); ++k) {
    EXPECT_EQ(dataset.frames[k].pan_us, expected[k].first);
    EXPECT_EQ(dataset.frames[k].tilt_us, expected[k].second);
    EXPECT_TRUE(dataset.frames[k].depth.empty());  // the desk rig has no depth
  }
  EXPECT_EQ(dataset.rig.camera.fx, rig.camera.fx);
}

class BlankCamera : public Camera {
 public:
  CapturedFrame grab() override { return {cv::Mat(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128)), cv::Mat()}; }
  bool has_depth() const override { return false; }
  std::string description() const override { return "blank"; }
};

TEST(Session, NoBoardAtTheRestPoseStopsBeforeTheSweep) {
  const io::DatasetRig rig = sim::dataset_rig(sim::desk_scenario(1));
  ScriptedLink link;
  BlankCamera camera;
  testing::TempDir dir;
  SessionOptions options;
  options.settle_s = 0.0;
  try {
    run_session(link, camera, rig, dir.path() / "live", options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the board is not in view at the rest pose (pan 1500.0 us, tilt 1500.0 us"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(link.moves.size(), 1u);  // only to rest
  // What was captured is on disk: the rig and the rest frame.
  EXPECT_EQ(io::read_dataset(dir.path() / "live").frames.size(), 1u);
}

TEST(Session, BadRangesAndAUsedDirectoryAreErrors) {
  const io::DatasetRig rig = sim::dataset_rig(sim::desk_scenario(1));
  ScriptedLink link;
  BlankCamera camera;
  testing::TempDir dir;
  SessionOptions options;
  options.pan_range_us = std::pair{1700.0, 1300.0};
  EXPECT_THROW(run_session(link, camera, rig, dir.path() / "a", options), InputError);
  options.pan_range_us = std::pair{500.0, 1300.0};  // below the board's limit of 600
  EXPECT_THROW(run_session(link, camera, rig, dir.path() / "b", options), InputError);
  EXPECT_TRUE(link.moves.empty());
  fs::create_directories(dir.path() / "used");
  std::ofstream(dir.path() / "used" / "x") << "x";
  EXPECT_THROW(run_session(link, camera, rig, dir.path() / "used", SessionOptions{}), FileError);
}

}  // namespace
}  // namespace pantilt::capture
