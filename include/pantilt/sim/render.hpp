/// @file render.hpp
/// Renders the synthetic rig's frames (OpenCV): an 8-bit colour image of the checkerboard in
/// front of a background plane, anti-aliased by supersampling the pixels near edges, blurred
/// slightly and with noise; and a 16-bit depth image registered to it (same camera), with the
/// sensor model's depth noise, mixed ("flying") pixels at depth edges, holes and dark-square
/// dropouts. Writes whole datasets (dataset.hpp's format) with truth.yaml beside them.
#pragma once

#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim {

struct RenderedFrame {
  cv::Mat color;  ///< CV_8UC3 (BGR)
  cv::Mat depth;  ///< CV_16UC1 in units of depth_scale_m, 0 = no reading; empty without depth
};

/// Unit rays through every pixel centre of a camera (undistorted), computed once per camera.
class RayMap {
 public:
  explicit RayMap(const PinholeCamera& camera);
  /// The ray through a sub-pixel position, interpolated between pixel centres.
  Eigen::Vector3d ray(double u, double v) const;
  const Eigen::Vector3f& at(int u, int v) const { return rays_[std::size_t(v) * std::size_t(width_) + std::size_t(u)]; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<Eigen::Vector3f> rays_;
};

/// Renders one frame of the sweep. Deterministic for the scenario's seed and the frame index.
RenderedFrame render_frame(const Scenario& scenario, const FrameObservation& frame, const RayMap& rays);

struct DatasetWriteOptions {
  bool images = true;
  /// Called after each frame is written (frames done, frames in all).
  std::function<void(int, int)> progress;
  /// Threads that render frames in parallel; 0: the hardware's.
  unsigned threads = 0;
};

/// What the rig's user knows of it, as a dataset's rig.yaml holds it: the camera, the depth
/// unit, the board and the nominal servos.
io::DatasetRig dataset_rig(const Scenario& scenario);

/// truth.yaml: the true calibration (a calibration file pt_aim reads), then a `truth:` section
/// with the preset, seed, the servos' behaviour, the board's pose and each frame's true angles.
std::string format_truth(const Scenario& scenario, const std::vector<FrameObservation>& frames);

/// The synthetic rig a dataset with truth.yaml was made from (by pt_sim or a sim: camera), as
/// far as later runs on it need: the preset and seed, then the file's true model (axes, servo
/// gains and backlash, limits, camera), the servos' behaviour, the board's pose, the sensor,
/// and rig.yaml's board and nominal servos. Throws InputError naming file, line and key.
Scenario read_truth(const std::filesystem::path& dataset);

/// Writes the sweep as a dataset in `directory` (created; it must not exist or be empty):
/// rig.yaml, frames.csv, corners.csv (RGB-D: the observed 3D corners; RGB only: from PnP of
/// the noisy corner pixels with the known board), truth.yaml, and unless told otherwise
/// color/*.png and depth/*.png. Written into a temporary directory beside it and renamed into
/// place, so a failure leaves nothing half-written.
void write_dataset(const Scenario& scenario, const std::filesystem::path& directory,
                   const DatasetWriteOptions& options = {});

/// The 3D corners a user's pipeline would get for a frame: RGB-D: the observations' 3D
/// corners; RGB only: PnP (OpenCV) of the noisy pixels with the known board and intrinsics.
std::vector<Eigen::Vector3d> measured_corners(const Scenario& scenario, const FrameObservation& frame);

}  // namespace pantilt::sim
