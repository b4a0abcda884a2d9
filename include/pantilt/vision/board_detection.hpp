/// @file board_detection.hpp
/// Finds a checkerboard's inner corners in an image (OpenCV): findChessboardCorners with
/// CALIB_CB_FAST_CHECK (a frame without a board costs milliseconds), falling back to
/// findChessboardCornersSB (on the image scaled to at most 960 px) when it fails; the corners
/// refined by cornerSubPix at full resolution. The corners come in the detector's own order; corner_order.hpp makes it
/// the same on every frame.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace pantilt::vision {

struct BoardDetection {
  bool found = false;
  /// cols x rows sub-pixel corners, in rows of `cols` (the detector's order).
  std::vector<Eigen::Vector2d> pixels;
  /// "findChessboardCorners" or "findChessboardCornersSB"; empty when not found.
  std::string detector;
  /// Why not, when not found: "no board" or "cut off at the image border".
  std::string reason;
};

/// `image`: 8-bit grey or BGR. cols x rows inner corners.
BoardDetection detect_board(const cv::Mat& image, int cols, int rows);

/// The smallest distance between neighbouring corners of a detection in rows of `cols`, px.
double corner_spacing_px(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows);

}  // namespace pantilt::vision
