// measured_corners() (measured_corners.hpp).
#include "pantilt/render/measured_corners.hpp"

#include <algorithm>
#include <optional>
#include <string>

#include "pantilt/core/error.hpp"

namespace pantilt::render {

// The synthetic rig this module renders and writes.
using namespace pantilt::sim;


vision::Corners3d measured_corners(const Scenario& s, const FrameObservation& frame) {
  vision::Corners3d measured;
  if (s.sensor.has_depth) {
    for (const CornerObservation& c : frame.corners) measured.camera_m.push_back(c.camera_m);
    return measured;
  }
  std::vector<Eigen::Vector2d> pixels;
  for (const CornerObservation& c : frame.corners) pixels.push_back(c.pixel);
  // The detector's noise as the covariances' scale: > 0, so that a noise-free sweep still whitens.
  std::optional<vision::Corners3d> pnp =
      vision::corners_from_pnp(pixels, s.board, s.truth.camera, std::max(s.sensor.pixel_sigma_px, 0.01));
  if (!pnp) throw Error("frame " + std::to_string(frame.frame) + ": PnP of the simulated board failed");
  return std::move(*pnp);
}

}  // namespace pantilt::render
