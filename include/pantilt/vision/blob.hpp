/// @file blob.hpp
/// A coloured blob as a target (tracking: a ball, a marker disc): the largest region of an image
/// within a colour range, its centre (intensity-weighted over its edge's anti-aliased pixels, so
/// finer than a pixel) and its size (the diameter of a disc of its area), from which a disc of
/// known size gives its range (range_from_diameter).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>

namespace pantilt::vision {

struct Blob {
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();
  double diameter_px = 0.0;  ///< of a disc with the blob's area
};

/// The largest connected region of `bgr` whose pixels lie within [low, high] per BGR channel
/// (at least `min_area_px` pixels), its centre weighted by how far each pixel is from the
/// background towards the blob's colour; empty when there is none.
std::optional<Blob> find_blob(const cv::Mat& bgr, const cv::Scalar& low, const cv::Scalar& high, double min_area_px = 12.0);

/// The range (m, along the ray) of a disc of `diameter_m` seen `diameter_px` across by a camera
/// of focal length `focal_px`.
inline double range_from_diameter(double diameter_m, double diameter_px, double focal_px) {
  return focal_px * diameter_m / diameter_px;
}

}  // namespace pantilt::vision
