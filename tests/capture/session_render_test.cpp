// The live session (pantilt::capture) against a scripted board and the sim camera at the
// commanded pulses: the order of the moves, the dataset it writes as it
// goes, the automatic ranges against the rig's true visibility; and the VideoCapture camera.
#include "pantilt/capture/session.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/capture/sim_camera.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "capture/scripted_link.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::capture {
namespace {

namespace fs = std::filesystem;

TEST(Session, SweepsInThePlannedOrderAndWritesTheDatasetAsItGoes) {
  const sim::Scenario s = sim::desk_scenario(2);
  const io::DatasetRig rig = render::dataset_rig(s);
  ScriptedLink link;
  // The library's sim camera, at the pulses last commanded on the scripted board.
  const std::unique_ptr<Camera> camera = make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
  testing::TempDir dir;
  SessionOptions options;
  options.settle_s = 0.0;
  options.pan_frames = 9;
  options.tilt_frames = 5;
  options.mixed.frames = 4;
  std::vector<std::string> lines;
  options.log = [&lines](const std::string& line) { lines.push_back(line); };
  const SessionResult result = run_session(link, *camera, rig, dir.path() / "live", options);

  // The moves: the plan for the ranges chosen, then back to rest.
  std::vector<std::pair<double, double>> expected =
      sweep_plan(rig.pan_servo.rest_us(), rig.tilt_servo.rest_us(), result.pan, result.tilt, options.mixed);
  expected.emplace_back(rig.pan_servo.rest_us(), rig.tilt_servo.rest_us());
  EXPECT_EQ(link.moves, expected);
  // The diagonal poses, 85 % of the way to the ranges' corners, keep the whole board in view.
  EXPECT_EQ(result.frames, 19);
  EXPECT_EQ(result.frames_with_board, 19);
  EXPECT_EQ(lines.size(), 20u);  // a line per frame and the sweep's ranges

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
  ASSERT_EQ(dataset.frames.size(), 19u);
  EXPECT_EQ(dataset.rest_frame, 0);
  for (std::size_t k = 0; k < dataset.frames.size(); ++k) {
    EXPECT_EQ(dataset.frames[k].pan_us, expected[k].first);
    EXPECT_EQ(dataset.frames[k].tilt_us, expected[k].second);
    EXPECT_TRUE(dataset.frames[k].depth.empty());  // the desk rig has no depth
  }
  EXPECT_EQ(dataset.rig.camera.fx, rig.camera.fx);
}

// The VideoCapture camera on an image sequence (OpenCV reads "frame_%03d.png" as a stream):
// frames in order, the flushed ones dropped, a size unlike the rig's an error naming both.
TEST(Camera, VideoCaptureReadsAStreamAndChecksItsSize) {
  sim::Scenario s = sim::desk_scenario(1);
  s.pan_frames = 3;  // 7 frames are enough of a stream
  s.tilt_frames = 3;
  const testing::TempDir dir;
  render::write_dataset(s, dir.path() / "d");
  const std::string pattern = (dir.path() / "d" / "color" / "frame_%03d.png").string();
  CameraOptions options;
  options.width = s.truth.camera.width;
  options.height = s.truth.camera.height;
  options.flush_frames = 1;
  OpenedCamera opened = open_camera(pattern, options);
  EXPECT_FALSE(opened.rig);  // a real camera's rig comes from rig.yaml
  EXPECT_FALSE(opened.camera->has_depth());
  const cv::Mat second = cv::imread((dir.path() / "d" / "color" / "frame_001.png").string());
  const CapturedFrame frame = opened.camera->grab();  // frame 0 dropped, frame 1 returned
  ASSERT_EQ(frame.color.size(), second.size());
  EXPECT_EQ(cv::norm(frame.color, second, cv::NORM_INF), 0.0);

  options.width = 640;
  options.height = 480;
  try {
    open_camera(pattern, options).camera->grab();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gives 1280 x 720 frames, but the rig's intrinsics are for 640 x 480"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(open_camera((dir.path() / "none_%03d.png").string(), options), InputError);
  EXPECT_THROW(open_camera("sim:desk", CameraOptions{}), InputError);  // no widths file named
  EXPECT_THROW(open_camera("sim:desk:x", options), InputError);
}

}  // namespace
}  // namespace pantilt::capture
