/// @file corners_3d.hpp
/// 3D corners from a detection. RGB-D: the depth around each sub-pixel corner fitted as the
/// board's plane (robustly: holes, flying pixels and dark-square dropouts are expected), the
/// corner back-projected along its undistorted ray. RGB only: the board's pose by PnP with
/// the known board and intrinsics, and each corner's covariance from the pose's.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "pantilt/core/checkerboard.hpp"
#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt::vision {

struct DepthFitOptions {
  /// Half-size of the window around the corner, px (the caller sizes it from the spacing).
  int half_window_px = 6;
  /// Fewest valid pixels, as a fraction of the window, for a corner to be kept.
  double min_valid_fraction = 0.25;
};

/// The corner at sub-pixel `pixel` in 3D (m), from a 16-bit depth image registered to the
/// colour camera (units of depth_scale_m, 0 = no reading): 1/z = a + b x + c y over the
/// window's valid pixels (x, y: undistorted normalised coordinates; exact for a plane),
/// refitted without pixels beyond 3 robust sigmas, evaluated at the corner's ray. Empty when
/// too few pixels are valid or the fit does not hold.
std::optional<Eigen::Vector3d> corner_from_depth(const cv::Mat& depth, double depth_scale_m,
                                                 const PinholeCamera& camera, const Eigen::Vector2d& pixel,
                                                 const DepthFitOptions& options = {});

/// A frame's corners in 3D (camera frame), each with its own covariance where the way they
/// were measured gives one (PnP; corners from depth have none: the calibrator's noise model
/// covers them).
struct Corners3d {
  std::vector<Eigen::Vector3d> camera_m;       ///< per corner, in the detection's order
  std::vector<Eigen::Matrix3d> covariance_m2;  ///< per corner, or empty
  double rms_reprojection_px = 0.0;            ///< PnP: the pose's reprojection RMS
};

/// PnP (OpenCV, iterative) of the whole board, `pixels` row-major (corner (r, c) at
/// board.corner_m(r, c)); the pose's covariance is pixel_sigma^2 (J^T J)^-1 from the
/// reprojection Jacobian, and each corner's follows from it. Empty when PnP fails. The one PnP
/// of the library: the images' corners (dataset_corners.hpp) and the synthetic rig's
/// (render/measured_corners.hpp) both come from here.
std::optional<Corners3d> corners_from_pnp(const std::vector<Eigen::Vector2d>& pixels, const Checkerboard& board,
                                          const PinholeCamera& camera, double pixel_sigma_px);

}  // namespace pantilt::vision
