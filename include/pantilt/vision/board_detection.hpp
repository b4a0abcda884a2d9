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
  /// Each pixel's covariance per unit image noise (px^2 per grey level^2: times the image's
  /// noise variance, it is the corner's), corner_covariance's; empty when the detector gives
  /// none (then every corner weighs the same).
  std::vector<Eigen::Matrix2d> covariances;
  /// "findChessboardCorners" or "findChessboardCornersSB"; empty when not found.
  std::string detector;
  /// Why not, when not found: "no board" or "cut off at the image border".
  std::string reason;
};

/// `image`: 8-bit grey or BGR. cols x rows inner corners.
BoardDetection detect_board(const cv::Mat& image, int cols, int rows);

/// The covariance of cornerSubPix's corner at `corner` (its converged estimate) per unit
/// noise variance of the image's grey levels, px^2, over its window of `half_window` pixels
/// each side. cornerSubPix solves sum_p w_p g_p g_p^T (q - p) = 0 over the window's pixels p
/// (g_p the central-difference gradient of the bilinearly sampled window, unscaled; w_p =
/// exp(-|p - q|^2 / half_window^2)). To first order a gradient's noise moves q by
///   dq = -A^-1 w_p (g_p (q - p)^T + g_p^T (q - p) I) dg_p,   A = sum_p w_p g_p g_p^T,
/// and each dg_p is a difference of the samples either side, each sample a mix of four image
/// pixels: so dq = sum over image pixels of J_m n_m, and cov(q) = sum_m J_m J_m^T per unit
/// variance of the pixels' independent noise n_m (CornerCovariance.MatchesTheSpread...: within
/// 4 % of cornerSubPix's spread over noise draws). `grey`: 8-bit single channel.
Eigen::Matrix2d corner_covariance(const cv::Mat& grey, const Eigen::Vector2d& corner, int half_window);

/// The smallest distance between neighbouring corners of a detection in rows of `cols`, px.
double corner_spacing_px(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows);

}  // namespace pantilt::vision
