/// @file noise_model.hpp
/// How a measured corner is uncertain, as the calibration weighs it: the noise model's kinds
/// (isotropic, rgbd, learned), the learned model's components and their estimate, and the
/// weighting a fit ends up using (its kind, or the corners' own covariances).
#pragma once

#include <cmath>

#include "pantilt/core/depth_noise.hpp"

namespace pantilt::calib {

/// The learned noise model's parts, each a standard deviation (the fit estimates their
/// squares, the variance components): a corner's lateral variance, across its viewing ray,
/// is (lateral_px z / fx)^2 + lateral_m^2 (the detector's pixel noise, and a metric part), and
/// its depth variance, along the optical axis, depth_m^2 + (depth_per_m2 z^2)^2 (a constant
/// part, and one growing as z^2: structured light, stereo). Together they cover a
/// time-of-flight sensor's curve, a constant axial noise, a z^2 law and isotropic noise.
struct NoiseComponents {
  double lateral_px = 0.1;
  double lateral_m = 0.0;
  double depth_m = 1.5e-3;
  double depth_per_m2 = 0.0;
};

/// How a corner's 3D position is uncertain.
struct NoiseModel {
  /// isotropic and rgbd are fixed; learned is estimated from the fit's own residuals (variance
  /// component estimation, started from `learned`'s values), for 3D corners without their
  /// own covariances.
  enum class Kind { isotropic, rgbd, learned };
  Kind kind = Kind::rgbd;
  /// isotropic: sigma of each coordinate.
  double sigma_m = 1e-3;
  /// rgbd: lateral sigma from the corner detector (px, with the camera's fx), and the axial
  /// depth sigma 1.5 - 0.5 z + 0.3 z^2 mm of a time-of-flight camera along the viewing ray.
  double pixel_sigma_px = 0.1;
  double fx_px = 1000.0;
  NoiseComponents learned;
  /// The sigma of a depth reading at `z_m` along the optical axis: rgbd's axial formula,
  /// learned's components, or isotropic's sigma.
  double depth_sigma_m(double z_m) const {
    switch (kind) {
      case Kind::isotropic: return sigma_m;
      case Kind::learned: return std::hypot(learned.depth_m, learned.depth_per_m2 * z_m * z_m);
      case Kind::rgbd: break;
    }
    return kinect_v2_depth_sigma_m(z_m);
  }
  /// The lateral sigma (m) at depth `z_m`, across the viewing ray.
  double lateral_sigma_m(double z_m) const {
    switch (kind) {
      case Kind::isotropic: return sigma_m;
      case Kind::learned: return std::hypot(learned.lateral_px * z_m / fx_px, learned.lateral_m);
      case Kind::rgbd: break;
    }
    return pixel_sigma_px * z_m / fx_px;
  }
};
const char* to_string(NoiseModel::Kind kind);

/// A learned noise model as the fit ended: the components and their 1-sigma (each the
/// sigma of the standard deviation), and how many fits it took.
struct NoiseEstimate {
  NoiseComponents components;
  NoiseComponents sigma;
  int fits = 0;
};

/// What a fit weighed the 3D corners by: its noise model's kind, or the corners' own
/// covariances (PnP corners carry theirs).
enum class NoiseWeighting { isotropic, rgbd, learned, own_covariances };
/// The calibration file's names: "isotropic", "rgbd", "learned", "own covariances".
const char* to_string(NoiseWeighting weighting);
/// The weighting a kind stands for.
NoiseWeighting weighting_of(NoiseModel::Kind kind);

}  // namespace pantilt::calib
