/// @file closed_loop.hpp
/// Aiming by looking again: the open-loop aim of a world target, then the camera finds the
/// target, and the pulses are corrected through the model's pixel-per-pulse Jacobian until it
/// lies within a tolerance of the chosen pixel or `max_looks` frames were taken.
///
/// What a look can and cannot correct. Each move settles somewhere in the servos' deadband, a
/// fresh draw every time (docs/aiming.md), and a move too small to leave it does nothing on a
/// real servo; the model's error is the same at every look. So each look k gives an estimate
/// of the command that would have landed exactly, c_k - J_k^-1 e_k (e_k the pixel error, J_k the
/// pixel's derivative in the pulses at c_k); their mean removes the model's error and averages
/// the settling draws, and the next command is that mean, arrived at from below (through a
/// take-up pose, so that the servo settles afresh even at the same pulse). A servo whose share
/// of the miss is within its half of the tolerance is not moved: it keeps the landing the camera
/// saw (a servo not commanded holds), and only the other settles again. The loop stops at
/// the first landing within the tolerance: what it keeps is a landing the camera saw to be
/// good, which open-loop aiming, even with the true model, cannot choose. Its floor is the
/// detection's noise and the 0.5 us pulse step (the pixel a step moves the target, about
/// 0.5 us x gain x fx).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/capture/camera.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/device/servo_link.hpp"

namespace pantilt::capture {

struct ClosedLoopOptions {
  /// Stop when the target is this close to the chosen pixel, px.
  double tolerance_px = 0.5;
  /// Frames taken at most (the open-loop one included); 1 is the open-loop aim, looked at.
  int max_looks = 5;
  /// After the board reports a move settled, before the frame is taken, s (board clock).
  double settle_s = 0.5;
  double move_timeout_s = 10.0;
};

/// One frame of the loop: the pulses commanded, and where the target was found.
struct Look {
  double pan_us = 0.0;
  double tilt_us = 0.0;
  std::optional<Eigen::Vector2d> error_px;  ///< found - chosen pixel; empty when not found
};

struct ClosedLoopAim {
  AimResult open_loop;      ///< the model's aim; nothing moved unless its status is ok
  std::vector<Look> looks;  ///< in order; the last is where the rig stays
  bool within_tolerance = false;
  /// Why the loop stopped: "within 0.5 px", "5 looks", "the target was not found", ...
  std::string stopped;
  CapturedFrame last_frame;  ///< the last look's frame
  /// The board's clock from the first move to the last frame, s.
  double elapsed_s = 0.0;
};

/// Finds the target in a frame taken at (pan_us, tilt_us): its pixel, or empty.
using TargetFinder = std::function<std::optional<Eigen::Vector2d>(const CapturedFrame& frame, double pan_us, double tilt_us)>;

/// Aims `model` (within the board's limits: device::within_board_limits) at `target_world_m`
/// to put it on `aim_options.pixel` (the principal point if empty), then looks and corrects as
/// the file's comment says. Throws device::DeviceError (the board), InputError (bad options).
ClosedLoopAim aim_closed_loop(device::ServoLink& link, Camera& camera, const PanTiltModel& model,
                              const Eigen::Vector3d& target_world_m, const TargetFinder& find_target,
                              const AimOptions& aim_options = {}, const ClosedLoopOptions& options = {});

/// One move as the live aims make it (the check, the closed loop, pt_view): through `approach`
/// (device::move_through: a take-up pose first when one is needed, which the camera is told of:
/// Camera::passed_through), then `settle_s` more on the board's clock.
device::ApproachedMove move_and_settle(device::ServoLink& link, Camera& camera, const PoseApproach& approach,
                                       double settle_s, double move_timeout_s);
/// The same to (pan_us, tilt_us) arriving from below as `model`'s pulses assume, from the pose
/// the board has now (device::move_approaching).
device::ApproachedMove move_and_settle(device::ServoLink& link, Camera& camera, const PanTiltModel& model, double pan_us,
                                       double tilt_us, double settle_s, double move_timeout_s);

/// The pixel-per-pulse Jacobian of where `target_world_m` appears, at the pose the pulses land
/// at arriving from below (columns: pan, tilt; px/us), by central differences of 0.5 us.
Eigen::Matrix2d pixel_per_pulse(const PanTiltModel& model, const Eigen::Vector3d& target_world_m, double pan_us,
                                double tilt_us);

}  // namespace pantilt::capture
