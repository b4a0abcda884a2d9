// aim_closed_loop(): the open-loop aim, then look and correct (closed_loop.hpp).
#include "pantilt/capture/closed_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"

namespace pantilt::capture {
namespace {

/// Where the model puts the target in the image with the servos at the pulses, arriving from below.
Eigen::Vector2d predicted_pixel(const PanTiltModel& model, const Eigen::Vector3d& target_world_m, double pan_us,
                                double tilt_us) {
  const JointAngles at = model.angles_from_below(pan_us, tilt_us);
  return model.camera.project(model.camera_from_world(target_world_m, at.pan_rad, at.tilt_rad));
}

/// The pulses clamped into the model's limits, on the firmware's step.
std::pair<double, double> within_limits(const PanTiltModel& model, double pan_us, double tilt_us) {
  return {quantise_pulse_us(std::clamp(pan_us, model.pan_servo.min_us(), model.pan_servo.max_us())),
          quantise_pulse_us(std::clamp(tilt_us, model.tilt_servo.min_us(), model.tilt_servo.max_us()))};
}

}  // namespace

device::ApproachedMove move_and_settle(device::ServoLink& link, Camera& camera, const PoseApproach& approach,
                                       double settle_s, double move_timeout_s) {
  const device::ApproachedMove move = device::move_through(link, approach, move_timeout_s);
  if (move.take_up) camera.passed_through(move.take_up->target_pan_us, move.take_up->target_tilt_us);
  link.wait_s(settle_s);  // on the board's clock: a simulated board's takes no real time
  return move;
}

device::ApproachedMove move_and_settle(device::ServoLink& link, Camera& camera, const PanTiltModel& model, double pan_us,
                                       double tilt_us, double settle_s, double move_timeout_s) {
  const device::ServoStatus now = link.status();
  return move_and_settle(link, camera,
                         pose_approach(model.pan_servo, model.tilt_servo, pan_us, tilt_us, now.target_pan_us, now.target_tilt_us),
                         settle_s, move_timeout_s);
}

Eigen::Matrix2d pixel_per_pulse(const PanTiltModel& model, const Eigen::Vector3d& target_world_m, double pan_us,
                                double tilt_us) {
  constexpr double kStep_us = 0.5;
  Eigen::Matrix2d J;
  J.col(0) = (predicted_pixel(model, target_world_m, pan_us + kStep_us, tilt_us) -
              predicted_pixel(model, target_world_m, pan_us - kStep_us, tilt_us)) / (2 * kStep_us);
  J.col(1) = (predicted_pixel(model, target_world_m, pan_us, tilt_us + kStep_us) -
              predicted_pixel(model, target_world_m, pan_us, tilt_us - kStep_us)) / (2 * kStep_us);
  return J;
}

ClosedLoopAim aim_closed_loop(device::ServoLink& link, Camera& camera, const PanTiltModel& model,
                              const Eigen::Vector3d& target_world_m, const TargetFinder& find_target,
                              const AimOptions& aim_options, const ClosedLoopOptions& options) {
  if (options.max_looks < 1) throw InputError("closed loop: max_looks must be at least 1");
  if (!(options.tolerance_px >= 0.0)) throw InputError("closed loop: the tolerance must be at least 0 px");
  if (!(options.settle_s >= 0.0)) throw InputError("closed loop: the settle time must be at least 0 s");
  ClosedLoopAim result;
  result.open_loop = aim(model, target_world_m, aim_options);
  if (result.open_loop.status != AimStatus::ok) {
    result.stopped = "the aim failed (" + std::string(to_string(result.open_loop.status)) + "): " + result.open_loop.message;
    return result;
  }
  const Eigen::Vector2d pixel = aim_options.pixel.value_or(model.camera.principal_point());
  const double start_s = link.now_s();
  auto [pan_us, tilt_us] = within_limits(model, result.open_loop.pan_us, result.open_loop.tilt_us);
  Eigen::Vector2d sum_exact = Eigen::Vector2d::Zero();  // sum over looks of the command that would have landed exactly
  bool hold[2] = {false, false};  // a servo whose landing is good enough stays where it settled
  for (int look = 1;; ++look) {
    const device::ServoStatus now = link.status();
    PoseApproach approach = pose_approach(model.pan_servo, model.tilt_servo, pan_us, tilt_us, now.target_pan_us, now.target_tilt_us);
    if (hold[0]) approach.pan = ServoApproach{now.target_pan_us, std::nullopt, 0.0};
    if (hold[1]) approach.tilt = ServoApproach{now.target_tilt_us, std::nullopt, 0.0};
    const device::ApproachedMove move = move_and_settle(link, camera, approach, options.settle_s, options.move_timeout_s);
    result.last_frame = camera.grab();
    Look seen{move.settled.target_pan_us, move.settled.target_tilt_us, std::nullopt};
    if (const std::optional<Eigen::Vector2d> found = find_target(result.last_frame, seen.pan_us, seen.tilt_us)) {
      seen.error_px = *found - pixel;
    }
    result.looks.push_back(seen);
    char why[80];
    if (!seen.error_px) {
      result.stopped = "the target was not found";
      break;
    }
    if (seen.error_px->norm() <= options.tolerance_px) {
      result.within_tolerance = true;
      std::snprintf(why, sizeof why, "within %.2f px", options.tolerance_px);
      result.stopped = why;
      break;
    }
    if (look == options.max_looks) {
      std::snprintf(why, sizeof why, "%d looks, %.2f px off", look, seen.error_px->norm());
      result.stopped = why;
      break;
    }
    const Eigen::Matrix2d J = pixel_per_pulse(model, target_world_m, seen.pan_us, seen.tilt_us);
    if (std::abs(J.determinant()) < 1e-12) {
      result.stopped = "the model's pixel does not move with the pulses here";
      break;
    }
    const Eigen::Vector2d miss_us = J.inverse() * *seen.error_px;
    sum_exact += Eigen::Vector2d(seen.pan_us, seen.tilt_us) - miss_us;
    const Eigen::Vector2d next = sum_exact / double(look);
    std::tie(pan_us, tilt_us) = within_limits(model, next.x(), next.y());
    // Each servo's share of the miss, px: one within its half of the tolerance is held (a move
    // would draw its settling afresh), the other moved to the mean of the looks' estimates.
    for (int axis = 0; axis < 2; ++axis) {
      hold[axis] = std::abs(miss_us[axis]) * J.col(axis).norm() <= options.tolerance_px / std::sqrt(2.0);
    }
    if (hold[0]) pan_us = seen.pan_us;
    if (hold[1]) tilt_us = seen.tilt_us;
  }
  result.elapsed_s = link.now_s() - start_s;
  return result;
}

}  // namespace pantilt::capture
