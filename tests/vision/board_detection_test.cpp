// detect_board() on drawn boards with known corners: a board the classic detector misses
// (small squares) is found by the fallback, its corners refined to a fraction of a pixel;
// a frame without a board is not found; a board over the border is cut off.
#include "pantilt/vision/board_detection.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace pantilt::vision {
namespace {

/// A (cols + 1) x (rows + 1)-square board of `square` px at (x0, y0) on white, blurred; the
/// inner corner (r, c) is at (x0 + (c + 1) square - 0.5, y0 + (r + 1) square - 0.5).
cv::Mat drawn_board(int cols, int rows, int square, int x0, int y0, double blur) {
  cv::Mat image(480, 640, CV_8UC1, cv::Scalar(255));
  for (int r = 0; r <= rows; ++r) {
    for (int c = 0; c <= cols; ++c) {
      if ((r + c) % 2 == 0) cv::rectangle(image, cv::Rect(x0 + c * square, y0 + r * square, square, square), cv::Scalar(0), cv::FILLED);
    }
  }
  if (blur > 0) cv::GaussianBlur(image, image, cv::Size(0, 0), blur);
  return image;
}

TEST(DetectBoard, TheFallbackFindsASmallBoardTheClassicDetectorMisses) {
  for (const int square : {8, 12}) {
    const cv::Mat image = drawn_board(10, 7, square, 100, 80, 0.0);
    const BoardDetection detection = detect_board(image, 10, 7);
    ASSERT_TRUE(detection.found) << square << ": " << detection.reason;
    EXPECT_EQ(detection.detector, "findChessboardCornersSB");
    // Whatever its order, every corner is within a tenth of a pixel of a true one.
    for (const Eigen::Vector2d& p : detection.pixels) {
      double best = HUGE_VAL;
      for (int r = 0; r < 7; ++r) {
        for (int c = 0; c < 10; ++c) {
          best = std::min(best, (p - Eigen::Vector2d(100 + (c + 1) * square - 0.5, 80 + (r + 1) * square - 0.5)).norm());
        }
      }
      EXPECT_LT(best, 0.1) << square;
    }
  }
}

TEST(DetectBoard, NoBoardAndACutOffBoardAreNotFound) {
  const BoardDetection blank = detect_board(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), 10, 7);
  EXPECT_FALSE(blank.found);
  EXPECT_EQ(blank.reason, "no board found (or only part of it in view)");
  // Only 6 of the 10 columns of corners in the image.
  const BoardDetection cut = detect_board(drawn_board(10, 7, 40, 400, 80, 1.0), 10, 7);
  EXPECT_FALSE(cut.found);
}

}  // namespace
}  // namespace pantilt::vision
