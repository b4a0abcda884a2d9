/// @file render.hpp
/// Renders the synthetic rig's frames (OpenCV): an 8-bit colour image of the checkerboard in
/// front of a background plane, anti-aliased by supersampling the pixels near edges, blurred
/// slightly and with noise; and a 16-bit depth image registered to it (same camera), with the
/// sensor model's depth noise, mixed ("flying") pixels at depth edges, holes and dark-square
/// dropouts. Datasets on disk: dataset_writer.hpp.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "pantilt/sim/scenario.hpp"

namespace pantilt::render {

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
RenderedFrame render_frame(const sim::Scenario& scenario, const sim::FrameObservation& frame, const RayMap& rays);

}  // namespace pantilt::render
