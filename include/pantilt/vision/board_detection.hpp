/// @file board_detection.hpp
/// Finds a checkerboard's inner corners in an image (OpenCV): findChessboardCorners with
/// CALIB_CB_FAST_CHECK (a frame without a board costs milliseconds), falling back to
/// findChessboardCornersSB when it fails, both on the image scaled to at most 960 px (which
/// bounds a frame's search to about a second at full HD, even with a board of another size in
/// view); the corners refined by cornerSubPix at full resolution, then by fit_corner (a model of
/// the corner's window fitted to its pixels), cornerSubPix's kept where the model does not fit.
/// The corners come in the detector's own order; corner_order.hpp makes it the same on every
/// frame.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <limits>
#include <vector>

namespace pantilt::vision {

struct BoardDetection {
  bool found = false;
  /// cols x rows sub-pixel corners, in rows of `cols` (the detector's order).
  std::vector<Eigen::Vector2d> pixels;
  /// Each pixel's covariance per unit image noise (px^2 per grey level^2: times the image's
  /// noise variance, it is the corner's): fit_corner's, or corner_covariance's for a corner
  /// cornerSubPix located; empty when the detector gives none (then every corner weighs the same).
  std::vector<Eigen::Matrix2d> covariances;
  /// The image's grey-level noise (board_image_noise): times `covariances`, each corner's own.
  double image_noise = std::numeric_limits<double>::quiet_NaN();
  /// "findChessboardCorners" or "findChessboardCornersSB"; empty when not found.
  std::string detector;
  /// Why not, when not found: "no board" or "cut off at the image border".
  std::string reason;
  /// How many corners the window's model (fit_corner) did not fit: those are cornerSubPix's.
  int classic_corners = 0;
};

/// A corner located by fit_corner.
struct CornerFit {
  /// False when the model did not converge near the start, or fitted no edge: then `pixel` is
  /// the start and nothing else is set.
  bool converged = false;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  /// Per unit noise variance of the grey levels, px^2 (as corner_covariance's).
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  /// The edges' fitted blur (the sigma of a Gaussian spread), px.
  double blur_px = 0.0;
};

/// The corner where two straight edges of a checkerboard cross, fitted to the window's grey
/// levels: I(x) = m + a erf(n1 . (x - c) / (sqrt2 s)) erf(n2 . (x - c) / (sqrt2 s)) over the
/// pixels within `half_window` of `start` (saturated ones left out), by Levenberg-Marquardt in
/// the corner c, the edges' normal angles, the blur s, m and a, from `start` and the edges'
/// directions `along` and `down` (to neighbouring corners). An ideal corner seen through any
/// point-symmetric spread (lens blur, the pixel's area, demosaicing) is point-symmetric about c,
/// and so is the model wherever its blur's shape is wrong, so the misfit does not move c; the
/// edges' own angles take up perspective. cornerSubPix's estimate, from bilinearly resampled
/// gradients, is off by 0.03 px on noise-free renders; this one by 0.007-0.008 px
/// (CornerFit.NoiseFreeCornersLieFarCloserToTheTruthThanCornerSubPixs).
/// The covariance is the fit's, (J^T J)^-1 of the corner, per unit grey-level variance.
CornerFit fit_corner(const cv::Mat& grey, const Eigen::Vector2d& start, const Eigen::Vector2d& along,
                     const Eigen::Vector2d& down, int half_window);

/// `image`: 8-bit grey or BGR. cols x rows inner corners.
BoardDetection detect_board(const cv::Mat& image, int cols, int rows);

/// The inner corners (across, down) of the checkerboard in view, whatever its size
/// (findChessboardCornersSB with CALIB_CB_LARGER); none when no board of at least 3 x 3 is seen.
std::optional<std::pair<int, int>> board_in_view(const cv::Mat& image);

/// What to tell a user whose image shows no cols x rows board: the size of the board in view
/// when it is another ("set board.cols: 10 and board.rows: 7"), else to count the corners.
std::string board_size_advice(const cv::Mat& image, int cols, int rows);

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

/// The image's grey-level noise (its sigma, grey levels) measured in the board's flat squares:
/// the mask N = [1 -2 1; -2 4 -2; 1 -2 1] cancels a square's brightness and any linear shading
/// of it, and turns white noise of sigma into 6 sigma, so sigma = sqrt(pi / 2) / 6 mean|N * I|
/// (Immerkaer 1996) over the inner half of every square the corners (in rows of `cols`) bound,
/// saturated pixels left out. NaN when no square gives a sample. `grey`: 8-bit single channel.
/// Times corner_covariance's per-unit covariance, it gives each corner's own.
double board_image_noise(const cv::Mat& grey, const std::vector<Eigen::Vector2d>& pixels, int cols, int rows);

/// The smallest distance between neighbouring corners of a detection in rows of `cols`, px.
double corner_spacing_px(const std::vector<Eigen::Vector2d>& pixels, int cols, int rows);

}  // namespace pantilt::vision
