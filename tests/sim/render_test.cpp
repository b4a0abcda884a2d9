// The synthetic rig against OpenCV's own checkerboard detector and against its own truth:
// corners found where the model projects them, depth where the model puts the board, the
// observation and image levels in agreement, byte-identical output for a seed.
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/render/measured_corners.hpp"
#include "pantilt/render/render.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "pantilt/io/dataset.hpp"
#include "pantilt/vision/board_detection.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::render {

using namespace pantilt::sim;

namespace {

Scenario noise_free(Scenario s) {
  s.sensor.pixel_sigma_px = 0.0;
  s.sensor.depth_noise = false;
  s.sensor.holes_per_frame = 0;
  s.sensor.flying_pixels = false;
  s.sensor.lateral_sigma_px = 0.0;
  s.sensor.image_noise_sigma = 0.0;
  return s;
}

/// Detected corners (pantilt::vision::detect_board: findChessboardCorners with FAST_CHECK,
/// then cornerSubPix), each matched to the nearest true projection: the largest distance, px.
double worst_detection_error(const Scenario& s, const FrameObservation& frame, const cv::Mat& color) {
  const vision::BoardDetection detection = vision::detect_board(color, s.board.cols, s.board.rows);
  EXPECT_TRUE(detection.found) << s.name << " frame " << frame.frame << ": " << detection.reason;
  if (!detection.found) return HUGE_VAL;
  EXPECT_EQ(detection.detector, "findChessboardCorners");
  EXPECT_EQ(detection.pixels.size(), frame.corners.size());
  double worst = 0.0;
  std::vector<bool> taken(frame.corners.size());
  for (const Eigen::Vector2d& p : detection.pixels) {
    double best = HUGE_VAL;
    std::size_t best_index = 0;
    for (std::size_t i = 0; i < frame.corners.size(); ++i) {
      const double d = (frame.corners[i].true_pixel - p).norm();
      if (d < best) {
        best = d;
        best_index = i;
      }
    }
    EXPECT_FALSE(taken[best_index]) << "two detections on one corner";
    taken[best_index] = true;
    worst = std::max(worst, best);
  }
  return worst;
}

/// Depth (m) at a sub-pixel position, bilinear between the four pixels around it.
double depth_at(const cv::Mat& depth, const Eigen::Vector2d& pixel, double scale_m) {
  const int u = int(std::floor(pixel.x()));
  const int v = int(std::floor(pixel.y()));
  const double a = pixel.x() - u;
  const double b = pixel.y() - v;
  const auto d = [&](int x, int y) { return double(depth.at<std::uint16_t>(y, x)) * scale_m; };
  return (1 - a) * (1 - b) * d(u, v) + a * (1 - b) * d(u + 1, v) + (1 - a) * b * d(u, v + 1) + a * b * d(u + 1, v + 1);
}

class RendererPreset : public ::testing::TestWithParam<std::string> {};

TEST_P(RendererPreset, OpenCvFindsEveryCornerWithinATenthOfAPixelOfTheTruth) {
  const Scenario s = noise_free(scenario_by_name(GetParam(), 1));
  const RayMap rays(s.truth.camera);
  double worst = 0.0;
  for (const FrameObservation& frame : observe_sweep(s)) {
    const RenderedFrame image = render_frame(s, frame, rays);
    worst = std::max(worst, worst_detection_error(s, frame, image.color));
    if (s.sensor.has_depth) {
      for (const CornerObservation& c : frame.corners) {
        // Noise-free depth is only quantised to depth_scale_m (1 mm): within half of it.
        EXPECT_NEAR(depth_at(image.depth, c.true_pixel, s.sensor.depth_scale_m), c.true_camera_m.z(),
                    s.sensor.depth_scale_m / 2 + 1e-6)
            << "frame " << frame.frame << " corner " << c.row << "," << c.col;
      }
    }
  }
  EXPECT_LT(worst, 0.1);
  RecordProperty("worst_corner_error_px", std::to_string(worst));
  std::cout << GetParam() << ": worst detected corner " << worst << " px from the truth\n";
}

INSTANTIATE_TEST_SUITE_P(Presets, RendererPreset, ::testing::Values("paper", "desk", "webcam"));

TEST(Renderer, NoisyDepthAtCornersIsWithinFourSigma) {
  Scenario s = paper_scenario(3);
  s.sensor.holes_per_frame = 0;  // holes are tested apart: a hole reads 0
  s.pan_frames = 10;             // 16 frames, 1,120 corners: enough to see a 4-sigma outlier
  s.tilt_frames = 5;
  const RayMap rays(s.truth.camera);
  int checked = 0;
  double worst_in_sigmas = 0.0;
  for (const FrameObservation& frame : observe_sweep(s)) {
    const RenderedFrame image = render_frame(s, frame, rays);
    for (const CornerObservation& c : frame.corners) {
      const Eigen::Vector2d nearest = c.true_pixel.array().round();
      const double measured = double(image.depth.at<std::uint16_t>(int(nearest.y()), int(nearest.x()))) * s.sensor.depth_scale_m;
      // The truth at that pixel centre: the board plane along its ray.
      const Eigen::Vector3d ray = s.truth.camera.ray(nearest);
      const Eigen::Vector3d n = (s.truth.world_T_camera(frame.true_angles.pan_rad, frame.true_angles.tilt_rad).inverse() *
                                 s.world_T_board).linear().col(2);
      const double z = n.dot(c.true_camera_m) / n.dot(ray) * ray.z();
      const double sigma = std::hypot(depth_sigma_m(z), s.sensor.depth_scale_m / std::sqrt(12.0));
      worst_in_sigmas = std::max(worst_in_sigmas, std::abs(measured - z) / sigma);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 16 * 70);
  EXPECT_LT(worst_in_sigmas, 4.0);
}

TEST(Renderer, HolesAndDropoutsReadZero) {
  Scenario s = noise_free(paper_scenario(4));
  s.sensor.holes_per_frame = 20;
  s.sensor.dark_square_dropout = 1.0;
  const RayMap rays(s.truth.camera);
  const FrameObservation frame = observe_sweep(s)[0];
  const RenderedFrame image = render_frame(s, frame, rays);
  // Every dark square reads nothing: the pixel at the centre of square (-1, -1) is 0.
  const Eigen::Vector3d centre_of_dark = s.world_T_board * Eigen::Vector3d(-0.05, -0.05, 0);
  const Eigen::Vector2d pixel = s.truth.camera.project(centre_of_dark).array().round();
  EXPECT_EQ(image.depth.at<std::uint16_t>(int(pixel.y()), int(pixel.x())), 0);
  const Eigen::Vector2d white = s.truth.camera.project(s.world_T_board * Eigen::Vector3d(0.05, -0.05, 0)).array().round();
  EXPECT_GT(image.depth.at<std::uint16_t>(int(white.y()), int(white.x())), 0);
}

TEST(Renderer, FlyingPixelsLieBetweenBoardAndBackground) {
  Scenario s = noise_free(paper_scenario(5));
  s.sensor.flying_pixels = true;
  const RayMap rays(s.truth.camera);
  const FrameObservation frame = observe_sweep(s)[0];
  const RenderedFrame image = render_frame(s, frame, rays);
  // Along the row through the board's middle, past its right edge: some pixel reads a depth
  // strictly between the board's (~2 m) and the background's (3.2 m).
  const double sq = s.board.square_m;
  const Eigen::Vector3d right_edge = s.world_T_board * Eigen::Vector3d(s.board.cols * sq + 0.75 * sq, 3 * sq, 0);
  const Eigen::Vector2d at = s.truth.camera.project(right_edge);
  int mixed = 0;
  for (int u = int(at.x()) - 3; u <= int(at.x()) + 3; ++u) {
    const double z = image.depth.at<std::uint16_t>(int(at.y()), u) * s.sensor.depth_scale_m;
    mixed += z > 2.1 && z < 3.1;
  }
  EXPECT_GE(mixed, 1);
}

TEST(Renderer, LateralNoiseMovesDepthOnlyAtDepthEdges) {
  Scenario s = noise_free(paper_scenario(6));
  s.sensor.flying_pixels = true;
  const RayMap rays(s.truth.camera);
  const FrameObservation frame = observe_sweep(s)[0];
  const cv::Mat still = render_frame(s, frame, rays).depth;
  s.sensor.lateral_sigma_px = 0.5;
  const cv::Mat shaken = render_frame(s, frame, rays).depth;
  cv::Mat differ;
  cv::compare(still, shaken, differ, cv::CMP_NE);
  const int changed = cv::countNonZero(differ);
  // The board's outline is ~3,000 px long at this distance; its mixed pixels move, the rest not.
  EXPECT_GT(changed, 100);
  EXPECT_LT(changed, 20000);
  // The board's centre and the background far from it read the same.
  const Eigen::Vector2d centre = s.truth.camera.project(s.world_T_board * Eigen::Vector3d(0.45, 0.3, 0));
  EXPECT_EQ(still.at<std::uint16_t>(int(centre.y()), int(centre.x())), shaken.at<std::uint16_t>(int(centre.y()), int(centre.x())));
  EXPECT_EQ(still.at<std::uint16_t>(20, 20), shaken.at<std::uint16_t>(20, 20));
}

std::string slurp(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

void expect_same_files(const std::filesystem::path& a, const std::filesystem::path& b, bool same) {
  bool all_same = true;
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(a)) {
    if (!entry.is_regular_file()) continue;
    const std::filesystem::path relative = std::filesystem::relative(entry.path(), a);
    all_same = all_same && slurp(entry.path()) == slurp(b / relative);
    ++files;
  }
  EXPECT_GT(files, 3);
  EXPECT_EQ(all_same, same) << a << " vs " << b;
}

TEST(WriteDataset, SameSeedSameBytesOtherSeedOtherBytes) {
  const testing::TempDir dir;
  Scenario s = desk_scenario(7);
  s.pan_frames = 6;
  s.tilt_frames = 5;
  write_dataset(s, dir.path() / "a");
  DatasetWriteOptions one_thread;
  one_thread.threads = 1;
  write_dataset(s, dir.path() / "b", one_thread);  // one thread: order does not matter
  expect_same_files(dir.path() / "a", dir.path() / "b", true);
  Scenario other = desk_scenario(8);
  other.pan_frames = 6;
  other.tilt_frames = 5;
  write_dataset(other, dir.path() / "c");
  expect_same_files(dir.path() / "a", dir.path() / "c", false);
}

TEST(WriteDataset, ObservationAndImageLevelsAgree) {
  const testing::TempDir dir;
  Scenario s = paper_scenario(9);
  s.pan_frames = 5;
  s.tilt_frames = 5;
  write_dataset(s, dir.path() / "images");
  DatasetWriteOptions no_images;
  no_images.images = false;
  write_dataset(s, dir.path() / "corners", no_images);
  for (const char* file : {"corners.csv", "truth.yaml", "rig.yaml"}) {
    EXPECT_EQ(slurp(dir.path() / "images" / file), slurp(dir.path() / "corners" / file)) << file;
  }
  // The written dataset reads back, with its images, and its rest frame is frame 0.
  const io::Dataset read = io::read_dataset(dir.path() / "images");
  EXPECT_EQ(read.rest_frame, 0);
  EXPECT_EQ(read.frames.size(), 11u);
  EXPECT_EQ(read.corners.size(), 11u * 70u);
  const io::Dataset without_images = io::read_dataset(dir.path() / "corners");
  EXPECT_TRUE(without_images.frames[0].color.empty());
}

TEST(WriteDataset, RgbOnlyCornersComeFromPnpCloseToTheTruth) {
  const Scenario s = desk_scenario(10);
  const FrameObservation frame = observe_sweep(s)[3];
  const std::vector<Eigen::Vector3d> measured = measured_corners(s, frame).camera_m;
  ASSERT_EQ(measured.size(), frame.corners.size());
  for (std::size_t i = 0; i < measured.size(); ++i) {
    // 0.05 px of noise on a 25 mm board at 0.7 m: PnP is good to well under a millimetre.
    EXPECT_LT((measured[i] - frame.corners[i].true_camera_m).norm(), 1e-3);
  }
}

TEST(WriteDataset, RefusesANonEmptyDirectoryAndLeavesItAlone) {
  const testing::TempDir dir;
  std::ofstream(dir.path() / "keep.txt") << "mine";
  Scenario s = desk_scenario(1);
  DatasetWriteOptions no_images;
  no_images.images = false;
  EXPECT_THROW(write_dataset(s, dir.path(), no_images), FileError);
  EXPECT_EQ(slurp(dir.path() / "keep.txt"), "mine");
}

}  // namespace
}  // namespace pantilt::render
