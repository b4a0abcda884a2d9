// What the synthetic rig's camera observes (scenario.hpp): the board's corners (pixels with
// the detector's noise, 3D from the noisy depth), a lone point, and the whole sweep on the true
// rig; what its user believes of it, and the calibration a perfect calibrator would return.
#include <cmath>

#include "internal.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim {

FrameObservation observe_frame(const Scenario& s, int frame_index, double pan_us, double tilt_us,
                               const JointAngles& true_angles, std::uint64_t part) {
  FrameObservation frame;
  frame.frame = frame_index;
  frame.pan_us = pan_us;
  frame.tilt_us = tilt_us;
  frame.true_angles = true_angles;
  frame.world_T_board = s.world_T_board;
  const PinholeCamera& camera = s.truth.camera;
  const Eigen::Isometry3d camera_T_board =
      s.truth.world_T_camera(true_angles.pan_rad, true_angles.tilt_rad).inverse() * s.world_T_board;
  const Eigen::Vector3d plane_normal = camera_T_board.linear().col(2);
  const double plane_offset = plane_normal.dot(camera_T_board.translation());
  Rng corner_rng = stream(s.seed, part, std::uint64_t(frame_index));
  for (int row = 0; row < s.board.rows; ++row) {
    for (int col = 0; col < s.board.cols; ++col) {
      CornerObservation c;
      c.row = row;
      c.col = col;
      c.true_camera_m = camera_T_board * s.board.corner_m(row, col);
      c.true_pixel = camera.project(c.true_camera_m);
      c.pixel = c.true_pixel + Eigen::Vector2d(normal(corner_rng, s.sensor.pixel_sigma_px),
                                               normal(corner_rng, s.sensor.pixel_sigma_px));
      c.camera_m = c.true_camera_m;
      if (s.sensor.has_depth) {
        // Depth where the (noisy) pixel looks at the board, read at the integer pixel when
        // the paper's colour-to-depth conversion is simulated.
        const Eigen::Vector2d lookup = s.sensor.integer_depth_lookup ? c.pixel.array().round().matrix() : c.pixel;
        const Eigen::Vector3d ray = camera.ray(lookup);
        const double z = (plane_offset / plane_normal.dot(ray)) * ray.z();
        const DepthNoise law = s.sensor.depth_noise_law;
        const double z_measured = z + (s.sensor.depth_noise ? normal(corner_rng, depth_sigma_m(law, z)) : 0.0);
        c.camera_m = camera.unproject(lookup, z_measured);
        if (s.sensor.depth_noise && law == DepthNoise::isotropic) {
          // The noise on the corner itself, not through the pixel.
          c.camera_m = c.true_camera_m;
          for (int axis = 0; axis < 3; ++axis) c.camera_m[axis] += normal(corner_rng, kIsotropicCornerSigma_m);
        }
        c.has_depth = true;
      }
      frame.corners.push_back(c);
    }
  }
  return frame;
}

CornerObservation observe_point(const Scenario& s, const Eigen::Vector3d& world_m, const JointAngles& true_angles,
                                std::uint64_t part, std::uint64_t index) {
  const PinholeCamera& camera = s.truth.camera;
  Rng rng = stream(s.seed, part, index);
  CornerObservation c;
  c.true_camera_m = s.truth.camera_from_world(world_m, true_angles.pan_rad, true_angles.tilt_rad);
  c.true_pixel = camera.project(c.true_camera_m);
  c.pixel = c.true_pixel + Eigen::Vector2d(normal(rng, s.sensor.pixel_sigma_px), normal(rng, s.sensor.pixel_sigma_px));
  c.camera_m = c.true_camera_m;
  if (s.sensor.has_depth) {
    const double z = c.true_camera_m.z();
    c.camera_m = camera.unproject(c.pixel, z + (s.sensor.depth_noise ? normal(rng, depth_sigma_m(s.sensor.depth_noise_law, z)) : 0.0));
    c.has_depth = true;
  }
  return c;
}

std::vector<FrameObservation> observe_sweep(const Scenario& s) {
  SimulatedRig rig(s, kServoStream);
  std::vector<Scenario> at;  // the scenario with its board at each station
  const auto [pan_range, tilt_range] = detail::station_zero_ranges(s);
  for (int station = 0; station < station_count(s); ++station) {
    at.push_back(s);
    at.back().world_T_board = detail::board_of_station(s, pan_range, tilt_range, station);
  }
  std::vector<FrameObservation> frames;
  for (const SweepPose& pose : sweep_poses(s)) {
    const JointAngles settled = rig.move_to(pose.pan_us, pose.tilt_us);
    frames.push_back(observe_frame(at[std::size_t(pose.station)], int(frames.size()), pose.pan_us, pose.tilt_us, settled,
                                   kCornerStream));
    frames.back().station = pose.station;
  }
  return frames;
}

NominalRig nominal_rig(const Scenario& scenario) {
  return {scenario.truth.camera, scenario.board, scenario.pan_nominal, scenario.tilt_nominal};
}

PanTiltModel true_calibration(const Scenario& scenario) {
  PanTiltModel model = scenario.truth;
  const auto with_backlash = [](const ServoMap& m, const ServoBehaviour& b) {
    return m.with_backlash(b.backlash_us);
  };
  model.pan_servo = with_backlash(model.pan_servo, scenario.pan_behaviour);
  model.tilt_servo = with_backlash(model.tilt_servo, scenario.tilt_behaviour);
  return model;
}

}  // namespace pantilt::sim
