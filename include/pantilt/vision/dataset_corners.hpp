/// @file dataset_corners.hpp
/// A dataset's images -> the calibrator's 3D corners: the board found in every frame (in
/// parallel), its corners put in one canonical order (corner_order.hpp), and each corner in
/// 3D from the depth image (RGB-D) or from the board's pose by PnP (RGB only). Frames where
/// the board is not found or is cut off are skipped with a warning naming the file; a missing
/// or unreadable image, or one of the wrong size or bit depth, is an InputError naming it.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/core/error.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/vision/board_detection.hpp"

namespace pantilt::vision {

/// An input error that another choice of the corner search or the camera would avoid: the
/// message says what was wrong, advice() what would help, for the caller to name in its own
/// terms (pipeline phrases it with pt_calibrate's options or Python's keywords).
class CornerSetupError : public InputError {
 public:
  enum class Advice {
    colour_only,      ///< take the corners from the colour image alone (PnP), not from depth
    give_intrinsics,  ///< give the camera's intrinsics instead of estimating them
  };
  CornerSetupError(const std::string& what, Advice advice) : InputError(what), advice_(advice) {}
  Advice advice() const { return advice_; }

 private:
  Advice advice_;
};

enum class CornerMode { rgbd, rgb, automatic };
const char* to_string(CornerMode mode);
CornerMode corner_mode_from_string(const std::string& name);  ///< rgbd, rgb or auto; throws InputError

struct CornerOptions {
  CornerMode mode = CornerMode::automatic;  ///< automatic: rgbd when every frame has a depth image
  /// The corner detector's noise (px): the PnP corners' covariance scales with it, and the
  /// corners' pixel covariances are scaled to it (their mean variance per axis is its square).
  double pixel_sigma_px = 0.1;
  /// Each corner's pixel covariance shaped by the detector's own (BoardDetection::covariances,
  /// the corner model's fit, vision::fit_corner); false, or a detector that gives none: every
  /// corner the same.
  bool corner_covariances = true;
  unsigned threads = 0;                      ///< 0: one per core
  /// Finds the board in one colour image; detect_board when empty. A place for another
  /// detector, and for tests that hand back frames in other orders.
  std::function<BoardDetection(const cv::Mat& image, int cols, int rows)> detector;
  std::function<void(int, int)> progress;    ///< (frames done, frames in all), from any thread
};

struct FrameCorners {
  int frame = 0;
  bool used = false;
  std::string warning;   ///< why the frame was skipped, naming its file
  std::string detector;  ///< which OpenCV detector found the board
  /// Canonical (row, col) order, index row * cols + col; RGB-D corners without enough valid
  /// depth are left out of `corners` (and counted in dropped_corners).
  std::vector<Eigen::Vector2d> pixels;
  std::vector<io::DatasetCorner> corners;
  std::vector<Eigen::Vector2d> corner_pixels;  ///< each of `corners`' pixel
  std::vector<Eigen::Matrix3d> covariance_m2;  ///< RGB only: per corner, from the PnP pose
  /// Each of `corners`' pixel covariance, px^2 (the detector's shape, scaled over the whole
  /// dataset to CornerOptions::pixel_sigma_px); empty without them.
  std::vector<Eigen::Matrix2d> pixel_covariance_px2;
  int dropped_corners = 0;
  /// The colour image's grey-level noise in the board's squares (board_image_noise); NaN when
  /// not measured.
  double image_noise = std::numeric_limits<double>::quiet_NaN();
};

struct DatasetCorners {
  CornerMode mode = CornerMode::rgbd;  ///< the mode used (never automatic)
  std::vector<FrameCorners> frames;    ///< one per dataset frame, in its order
  int frames_used = 0;
  int dropped_corners = 0;
  std::vector<std::string> warnings;   ///< the skipped frames' warnings
  /// The pixel noise the images themselves predict for the corners (px, the RMS over them):
  /// each frame's grey-level noise through its corners' detector covariance, before the
  /// covariances are scaled to the detector's sigma. NaN without covariances.
  double image_pixel_sigma_px = std::numeric_limits<double>::quiet_NaN();

  /// Every used frame's corners, in frame order, their pixels, and their covariances (RGB
  /// only; else empty), as pipeline::input_from_dataset takes them.
  std::vector<io::DatasetCorner> all_corners() const;
  std::vector<Eigen::Vector2d> all_pixels() const;
  std::vector<Eigen::Matrix3d> all_covariances() const;
  std::vector<Eigen::Matrix2d> all_pixel_covariances() const;  ///< empty when any frame has none
};

/// One image's board corners in the detector's order (corner_order.hpp puts them in a frame's
/// canonical one), each in 3D in the camera frame: from `depth` (16-bit, registered, the rig's
/// depth_scale_m) when it is not empty, else from the board's PnP pose with the rig's camera.
/// What dataset_corners does for each frame, and what a live check does with a frame it grabbed.
struct ImageCorners {
  BoardDetection detection;  ///< found is false when the board was not found or PnP failed
  std::vector<std::optional<Eigen::Vector3d>> points;  ///< per pixel; depth: empty where too few readings
  std::vector<Eigen::Matrix3d> covariances;            ///< PnP: per corner, from the pose; else empty
  std::string failure;                                 ///< why not found ("no board", "PnP failed", ...)
  bool found() const { return detection.found; }
};
ImageCorners image_corners(const cv::Mat& color, const cv::Mat& depth, const io::DatasetRig& rig,
                           const CornerOptions& options = {});

/// Throws InputError (bad or missing images, no board in the rest frame, an undecidable
/// corner order) with a message naming the frame and file.
DatasetCorners dataset_corners(const io::Dataset& dataset, const CornerOptions& options = {});

/// The camera's intrinsics from the sweep's detected corners alone: OpenCV's calibrateCamera
/// (Zhang's method, every view its own pose) over the frames where the whole board was
/// found, fx, fy, cx, cy, k1, k2, p1, p2 (k3 held at 0). A start for the bundle fit, which
/// ties the views together through the rig.
struct IntrinsicsEstimate {
  PinholeCamera camera;
  double rms_reprojection_px = 0.0;
  int frames = 0;
};
/// Throws InputError when fewer than 3 frames show the whole board. With `start`, Zhang's
/// method starts from it (CALIB_USE_INTRINSIC_GUESS) instead of its own closed form.
IntrinsicsEstimate estimate_intrinsics(const DatasetCorners& found, const Checkerboard& board, int width, int height,
                                       const PinholeCamera* start = nullptr);

}  // namespace pantilt::vision
