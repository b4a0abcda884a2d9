/// @file measured_corners.hpp
/// The 3D corners a user's pipeline would get for a frame of the synthetic rig, at the fast
/// (no image) level: RGB-D the observations' 3D corners (depth at the noisy pixels); RGB only
/// PnP (vision/corners_3d.hpp) of the noisy pixels with the known board and intrinsics, each
/// corner with its covariance.
#pragma once

#include "pantilt/sim/scenario.hpp"
#include "pantilt/vision/corners_3d.hpp"

namespace pantilt::render {

/// Throws Error when PnP fails (it does not on a frame the sweep keeps in view).
vision::Corners3d measured_corners(const sim::Scenario& scenario, const sim::FrameObservation& frame);

}  // namespace pantilt::render
