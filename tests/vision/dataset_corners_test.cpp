// dataset_corners() on a rendered desk dataset with a detector that hands frames back in
// other orders (as OpenCV's two detectors and a 180-deg-symmetric board do): the canonical
// corners are the same whatever the order; a frame whose corners no grid symmetry explains
// stops with a message naming it. Labelled slow (it renders the dataset).
#include "pantilt/vision/dataset_corners.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>

#include "pantilt/core/error.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/vision/corner_order.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::vision {
namespace {

const io::Dataset& desk() {
  static testing::TempDir directory;
  static const io::Dataset dataset = [] {
    render::write_dataset(sim::scenario_by_name("desk", 51), directory.path() / "desk");
    return io::read_dataset(directory.path() / "desk");
  }();
  return dataset;
}

/// A detector that hands back the board of its n-th call (frame n) reordered by map_of(n)
/// (empty: as found).
CornerOptions reordering(std::function<std::vector<int>(int cols, int rows, int call)> map_of) {
  CornerOptions options;
  options.threads = 1;  // the calls come in frame order
  auto calls = std::make_shared<int>(0);
  options.detector = [map_of, calls](const cv::Mat& image, int cols, int rows) {
    BoardDetection detection = detect_board(image, cols, rows);
    const std::vector<int> map = map_of(cols, rows, (*calls)++);
    if (detection.found && !map.empty()) detection.pixels = reorder(detection.pixels, map);
    return detection;
  };
  return options;
}

TEST(DatasetCorners, FramesHandedBackReversedOrMirroredGiveTheSameCorners) {
  CornerOptions plain;
  plain.threads = 1;
  const DatasetCorners reference = dataset_corners(desk(), plain);
  ASSERT_EQ(reference.frames_used, int(desk().frames.size()));
  // Every frame through a symmetry of the grid (the rest frame too): 180 deg, mirrors, in turn.
  const DatasetCorners reordered = dataset_corners(desk(), reordering([](int cols, int rows, int call) {
    return grid_symmetries(cols, rows)[std::size_t((call + 1) % 4)];
  }));
  ASSERT_EQ(reordered.frames.size(), reference.frames.size());
  for (std::size_t k = 0; k < reference.frames.size(); ++k) {
    EXPECT_EQ(reordered.frames[k].pixels, reference.frames[k].pixels) << "frame " << k;
    ASSERT_EQ(reordered.frames[k].corners.size(), reference.frames[k].corners.size());
    for (std::size_t i = 0; i < reference.frames[k].corners.size(); ++i) {
      EXPECT_LT((reordered.frames[k].corners[i].camera_m - reference.frames[k].corners[i].camera_m).norm(), 1e-9);
    }
  }
}

TEST(DatasetCorners, AFrameWhoseOrderNoSymmetryExplainsStopsWithItsName) {
  const CornerOptions options = reordering([](int cols, int rows, int call) {
    if (call != 7) return std::vector<int>{};
    std::vector<int> shuffled(std::size_t(cols * rows));
    for (std::size_t i = 0; i < shuffled.size(); ++i) shuffled[i] = int(i);
    sim::Rng rng(3);
    for (std::size_t i = shuffled.size() - 1; i > 0; --i) std::swap(shuffled[i], shuffled[rng() % (i + 1)]);
    return shuffled;
  });
  try {
    dataset_corners(desk(), options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_TRUE(std::regex_search(e.what(), std::regex("color/frame_007.png: the corner order cannot be decided"))) << e.what();
  }
}

}  // namespace
}  // namespace pantilt::vision
