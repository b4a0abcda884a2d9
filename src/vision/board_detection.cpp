// detect_board(): the classic detector with a fast rejection of frames without a board; the
// sector-based detector on a reduced image as the fallback; the corners of either refined
// with a window sized from the corner spacing; corners too near the border for the
// refinement count as a board cut off.
#include "pantilt/vision/board_detection.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace pantilt::vision {

double corner_spacing_px(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows) {
  double spacing = HUGE_VAL;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const Eigen::Vector2d& p = pixels[std::size_t(r * cols + c)];
      if (c + 1 < cols) spacing = std::min(spacing, (pixels[std::size_t(r * cols + c + 1)] - p).norm());
      if (r + 1 < rows) spacing = std::min(spacing, (pixels[std::size_t((r + 1) * cols + c)] - p).norm());
    }
  }
  return spacing;
}

BoardDetection detect_board(const cv::Mat& image, int cols, int rows) {
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  }
  const cv::Size pattern(cols, rows);
  BoardDetection detection;
  std::vector<cv::Point2f> corners;
  if (cv::findChessboardCorners(grey, pattern, corners,
                                cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK)) {
    detection.detector = "findChessboardCorners";
  } else {
    // The sector-based detector finds boards the classic one misses (small squares, blur),
    // but costs 0.2 s on a full-HD frame without a board (and a second more with its
    // ACCURACY flag): it runs on the image scaled to at most 960 px, and its corners are
    // refined at full resolution below, as the classic ones are.
    const double scale = std::min(1.0, 960.0 / double(std::max(grey.cols, grey.rows)));
    cv::Mat small = grey;
    if (scale < 1.0) cv::resize(grey, small, cv::Size(), scale, scale, cv::INTER_AREA);
    if (!cv::findChessboardCornersSB(small, pattern, corners, 0)) {
      detection.reason = "no board found (or only part of it in view)";
      return detection;
    }
    for (cv::Point2f& p : corners) p = (p + cv::Point2f(0.5f, 0.5f)) / float(scale) - cv::Point2f(0.5f, 0.5f);
    detection.detector = "findChessboardCornersSB";
  }
  for (const cv::Point2f& p : corners) detection.pixels.emplace_back(p.x, p.y);
  // The refinement window: a quarter of the corner spacing each side, so it never reaches the
  // next corner; it must fit inside the image.
  const double spacing = corner_spacing_px(detection.pixels, cols, rows);
  const int half = std::clamp(int(spacing / 4), 2, 10);
  for (const Eigen::Vector2d& p : detection.pixels) {
    if (p.x() < half + 1 || p.y() < half + 1 || p.x() > grey.cols - half - 2 || p.y() > grey.rows - half - 2) {
      detection.pixels.clear();
      detection.detector.clear();
      detection.reason = "the board is cut off at the image border";
      return detection;
    }
  }
  cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
  for (std::size_t i = 0; i < corners.size(); ++i) detection.pixels[i] = Eigen::Vector2d(corners[i].x, corners[i].y);
  detection.found = true;
  return detection;
}

}  // namespace pantilt::vision
