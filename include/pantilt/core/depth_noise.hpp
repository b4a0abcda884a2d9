/// @file depth_noise.hpp
/// The depth noise of a time-of-flight camera, which both the synthetic rig (sim) and the
/// calibrator's rgbd noise model (calib) assume: the Kinect v2's axial sigma as Fankhauser et
/// al. (2015) measured it, 1.5 - 0.5 z + 0.3 z^2 mm along the optical axis, z in metres.
#pragma once

namespace pantilt {

/// The Kinect v2's axial depth sigma (m) at depth `z_m` (m) along the optical axis.
inline double kinect_v2_depth_sigma_m(double z_m) { return (1.5 - 0.5 * z_m + 0.3 * z_m * z_m) * 1e-3; }

}  // namespace pantilt
