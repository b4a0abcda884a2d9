// The live session (pantilt::capture) against a scripted board and the sim camera at the
// commanded pulses: the order of the moves, the dataset it writes as it
// goes, the automatic ranges against the rig's true visibility; and the VideoCapture camera.
#include "pantilt/capture/session.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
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
  options.settle_s = 0.25;  // waited on the board's clock (the scripted board's takes no real time)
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
  EXPECT_DOUBLE_EQ(link.clock_s, 19 * 0.25);  // the settle time after each frame's move, through the board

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

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// A session of the desk rig with two stations and a placement, stopped (options.cancelled)
/// before move `stop_at` when it is positive.
struct StoppableSession {
  sim::Scenario s = half_size(sim::desk_scenario(3));
  io::DatasetRig rig = render::dataset_rig(s);
  SessionOptions options;
  /// The desk rig's camera at half its size (a quarter of the pixels to render).
  static sim::Scenario half_size(sim::Scenario scenario) {
    scenario.truth.camera = scenario.truth.camera.resized(0.5);
    return scenario;
  }
  StoppableSession(int stations, int placements) {
    options.settle_s = 0.0;
    options.pan_frames = 5;
    options.tilt_frames = 5;
    options.mixed.frames = 2;
    options.stations = stations;
    options.placements = placements;
  }
  SessionResult run(const fs::path& dataset, int stop_at, ExistingDataset existing, std::vector<std::string>* asked = nullptr) {
    ScriptedLink link;
    const std::unique_ptr<Camera> camera = make_sim_camera(s, [&link] { return link.moves.back(); }, "the scripted board");
    SessionOptions o = options;
    o.existing = existing;
    int moves = 0;
    o.cancelled = [&] { return stop_at > 0 && ++moves >= stop_at; };
    o.place_board = [asked](int station, const std::string&) {
      if (asked != nullptr) asked->push_back(std::to_string(station));
    };
    return run_session(link, *camera, rig, dataset, o);
  }
};

// Stopped part-way (in station 1's sweep), the dataset keeps
// the frames so far and says so; resumed with the same options, the session keeps them (their
// images untouched), asks only for the stations not yet complete, and ends with the dataset an
// uninterrupted session writes.
TEST(Session, AnInterruptedSessionResumesToTheDatasetAnUninterruptedOneWrites) {
  testing::TempDir dir;
  StoppableSession session(2, 1);
  session.run(dir.path() / "whole", 0, ExistingDataset::refuse);
  const io::Dataset complete = io::read_dataset(dir.path() / "whole");
  ASSERT_EQ(complete.frames.size(), 3u * (1 + 5 + 5 + 2));  // each station's and the placement's
  // Moves: 13 for station 0, then station 1's search (a few) and sweep, then the placement's:
  // stopped in station 1's sweep (station 0 complete, station 1 searched again).
  for (const int stop_at : {22}) {
    const fs::path dataset = dir.path() / ("stopped-" + std::to_string(stop_at));
    try {
      session.run(dataset, stop_at, ExistingDataset::refuse);
      FAIL() << "not stopped";
    } catch (const Cancelled& e) {
      EXPECT_NE(std::string(e.what()).find(dataset.string() + " keeps the "), std::string::npos) << e.what();
    }
    const io::Dataset partial = io::read_dataset(dataset, {false, true});
    ASSERT_GT(partial.frames.size(), 0u);
    ASSERT_LT(partial.frames.size(), complete.frames.size());
    const std::string first_image = file_text(dataset / partial.frames.front().color);
    // A new session refuses the used directory, naming both ways on.
    try {
      session.run(dataset, 0, ExistingDataset::refuse);
      FAIL() << "a used directory was written";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos) << e.what();
    }
    std::vector<std::string> asked;
    const SessionResult resumed = session.run(dataset, 0, ExistingDataset::resume, &asked);
    EXPECT_EQ(resumed.kept, int(partial.frames.size())) << stop_at;
    EXPECT_EQ(resumed.frames, int(complete.frames.size()));
    // The sim camera replays the frames kept (Camera::replay), so the dataset and its truth are
    // the uninterrupted session's, to the byte.
    EXPECT_EQ(file_text(dataset / "frames.csv"), file_text(dir.path() / "whole" / "frames.csv")) << stop_at;
    EXPECT_EQ(file_text(dataset / "truth.yaml"), file_text(dir.path() / "whole" / "truth.yaml")) << stop_at;
    for (const io::DatasetFrame& f : complete.frames) {
      EXPECT_EQ(file_text(dataset / f.color), file_text(dir.path() / "whole" / f.color)) << f.color << ", " << stop_at;
    }
    EXPECT_EQ(file_text(dataset / partial.frames.front().color), first_image);
    // Stations 1 and 2 (the placement) are asked for unless the first run completed them.
    const int last_station = partial.frames.back().station;
    std::vector<std::string> expected;
    for (int station = std::max(1, last_station); station <= 2; ++station) expected.push_back(std::to_string(station));
    EXPECT_EQ(asked, expected) << "stopped before move " << stop_at;
  }
}

TEST(Session, ResumingWithOtherOptionsOrRigIsRefusedAndOverwriteReplacesOnlyADataset) {
  testing::TempDir dir;
  StoppableSession session(1, 0);
  const fs::path dataset = dir.path() / "d";
  EXPECT_THROW(session.run(dataset, 8, ExistingDataset::refuse), Cancelled);
  StoppableSession other(1, 0);
  other.options.pan_frames = 7;
  try {
    other.run(dataset, 0, ExistingDataset::resume);
    FAIL() << "resumed with other options";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv: --resume: its frame 2 is"), std::string::npos) << e.what();
  }
  StoppableSession moved(1, 0);
  moved.rig.board.square_m *= 1.1;
  EXPECT_THROW(moved.run(dataset, 0, ExistingDataset::resume), InputError);  // another rig.yaml

  // --overwrite: the dataset replaced by a whole session's.
  const SessionResult replaced = other.run(dataset, 0, ExistingDataset::overwrite);
  EXPECT_EQ(replaced.kept, 0);
  EXPECT_EQ(io::read_dataset(dataset).frames.size(), std::size_t(replaced.frames));
  // A directory with anything but a dataset's files is not replaced.
  std::ofstream(dataset / "notes.txt") << "mine\n";
  try {
    other.run(dataset, 0, ExistingDataset::overwrite);
    FAIL() << "overwrote a foreign file";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("notes.txt is not a dataset's file"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(dataset / "notes.txt") && fs::exists(dataset / "frames.csv"));
  // --resume of a directory without a session's dataset.
  fs::create_directories(dir.path() / "other");
  std::ofstream(dir.path() / "other" / "x") << "x\n";
  EXPECT_THROW(session.run(dir.path() / "other", 0, ExistingDataset::resume), FileError);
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
