// The live session (pantilt::capture) against a scripted board: the errors, before the sweep
// and on the way (session_render_test.cpp has the sweeps themselves).
#include "pantilt/capture/session.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/core/error.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "capture/scripted_link.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::capture {
namespace {

namespace fs = std::filesystem;

class BlankCamera : public Camera {
 public:
  CapturedFrame grab() override { return {cv::Mat(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128)), cv::Mat()}; }
  bool has_depth() const override { return false; }
  std::string description() const override { return "blank"; }
};

/// The InputError a session stops with (settling at once), or "no error".
std::string rest_pose_error(ScriptedLink& link, Camera& camera, const io::DatasetRig& rig, const fs::path& dataset) {
  SessionOptions options;
  options.settle_s = 0.0;
  try {
    run_session(link, camera, rig, dataset, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Session, NoBoardAtTheRestPoseStopsBeforeTheSweep) {
  const io::DatasetRig rig = render::dataset_rig(sim::desk_scenario(1));
  ScriptedLink link;
  BlankCamera camera;
  testing::TempDir dir;
  const std::string message = rest_pose_error(link, camera, rig, dir.path() / "live");
  EXPECT_NE(message.find("the board is not in view at the rest pose (pan 1500.0 us, tilt 1500.0 us"), std::string::npos)
      << message;
  EXPECT_EQ(link.moves.size(), 1u);  // only to rest
  // What was captured is on disk: the rig and the rest frame.
  EXPECT_EQ(io::read_dataset(dir.path() / "live").frames.size(), 1u);
}

/// Shows one image, whatever the pose.
class StillCamera : public Camera {
 public:
  explicit StillCamera(cv::Mat image) : image_(std::move(image)) {}
  CapturedFrame grab() override { return {image_.clone(), cv::Mat()}; }
  bool has_depth() const override { return false; }
  std::string description() const override { return "still"; }

 private:
  cv::Mat image_;
};

// A rig.yaml whose board is one corner smaller each way than the one in view: the session
// stops at the rest pose and says which board it sees.
TEST(Session, ABoardOfAnotherSizeAtTheRestPoseIsNamed) {
  sim::Scenario s = sim::desk_scenario(1);
  s.pan_frames = 3;
  s.tilt_frames = 3;
  testing::TempDir dir;
  render::write_dataset(s, dir.path() / "rendered");
  StillCamera camera(cv::imread((dir.path() / "rendered" / "color" / "frame_000.png").string()));
  io::DatasetRig rig = render::dataset_rig(s);
  rig.board.cols -= 1;
  rig.board.rows -= 1;
  ScriptedLink link;
  const std::string message = rest_pose_error(link, camera, rig, dir.path() / "live");
  EXPECT_NE(message.find("the image shows a board of 9 x 6 inner corners, and rig.yaml's board is 8 x 5"), std::string::npos)
      << message;
  EXPECT_EQ(link.moves.size(), 1u);
}

TEST(Session, BadRangesAndAUsedDirectoryAreErrors) {
  const io::DatasetRig rig = render::dataset_rig(sim::desk_scenario(1));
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

// Issue 29: what the board's limits and the frame counts forbid is told before the first move
// (no frame, no directory): a rest pulse outside the limits, limits too narrow for the sweep
// the calibration needs, too few frames for a sweep or for an axis's covariance.
TEST(Session, WhatTheBoardAndTheFrameCountsForbidIsToldBeforeTheFirstMove) {
  const io::DatasetRig rig = render::dataset_rig(sim::desk_scenario(1));
  BlankCamera camera;
  testing::TempDir dir;
  const auto refusal = [&](const device::ServoLimits& limits, const SessionOptions& options) {
    ScriptedLink link;
    link.board_limits = limits;
    std::string message = "no error";
    try {
      run_session(link, camera, rig, dir.path() / "never", options);
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_TRUE(link.moves.empty()) << message;
    EXPECT_FALSE(fs::exists(dir.path() / "never")) << message;
    return message;
  };
  SessionOptions options;
  EXPECT_NE(refusal({1600, 2400, 600, 2400}, options).find("the pan rest pulse 1500.0 us lies outside the board's limits 1600.0..2400.0"),
            std::string::npos);
  EXPECT_NE(refusal({600, 2400, 1490, 1510}, options).find("the tilt sweep can cover at most 20.0 us, 1.8 deg"),
            std::string::npos);
  options.tilt_frames = 3;
  EXPECT_NE(refusal({600, 2400, 600, 2400}, options).find("--pan-frames and --tilt-frames must be 5..1000"), std::string::npos);
  options.tilt_frames = 5;
  options.mixed.frames = 0;
  EXPECT_NE(refusal({600, 2400, 600, 2400}, options).find("the session would move tilt in 5 frames; its axis's covariance needs at least 6"),
            std::string::npos);
}

}  // namespace
}  // namespace pantilt::capture
