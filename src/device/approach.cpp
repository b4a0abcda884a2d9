// Moves that arrive from below (move_approaching): the take-up pose, then the final one; and
// the model narrowed to the board's limits they are planned within.
#include <algorithm>
#include <cstdio>
#include <tuple>

#include "pantilt/core/servo_map.hpp"
#include "pantilt/device/servo_link.hpp"

namespace pantilt::device {

PanTiltModel within_board_limits(PanTiltModel model, const ServoLimits& board) {
  for (const auto& [name, servo, low_us, high_us] : {std::tuple{"pan", &model.pan_servo, board.pan_min_us, board.pan_max_us},
                                                     std::tuple{"tilt", &model.tilt_servo, board.tilt_min_us, board.tilt_max_us}}) {
    const double min_us = std::max(servo->min_us(), low_us);
    const double max_us = std::min(servo->max_us(), high_us);
    if (!(min_us <= servo->rest_us() && servo->rest_us() <= max_us && min_us < max_us)) {
      char message[240];
      std::snprintf(message, sizeof message,
                    "the board's %s limits %.1f..%.1f us and the calibration's %.1f..%.1f us leave no range that holds the "
                    "rest pulse %.1f us: is this the board the rig was calibrated with?",
                    name, low_us, high_us, servo->min_us(), servo->max_us(), servo->rest_us());
      throw DeviceError(message);
    }
    *servo = servo->with_limits(min_us, max_us);
  }
  return model;
}

std::vector<std::string> ApproachedMove::warnings() const {
  std::vector<std::string> out;
  for (const auto& [name, servo] : {std::pair{"pan", &approach.pan}, std::pair{"tilt", &approach.tilt}}) {
    if (servo->short_us > 0.0) {
      char text[240];
      std::snprintf(text, sizeof text,
                    "the %s take-up at %g us is the lower limit, less than a backlash below: the servo may stay up to %g us "
                    "above the aimed angle",
                    name, *servo->take_up_us, servo->short_us);
      out.emplace_back(text);
    }
  }
  return out;
}

ApproachedMove move_approaching(ServoLink& link, const PanTiltModel& model, double pan_us, double tilt_us,
                                double settle_timeout_s) {
  const ServoStatus now = link.status();
  return move_through(link, pose_approach(model.pan_servo, model.tilt_servo, pan_us, tilt_us, now.target_pan_us, now.target_tilt_us),
                      settle_timeout_s);
}

ApproachedMove move_through(ServoLink& link, const PoseApproach& approach, double settle_timeout_s) {
  ApproachedMove move;
  move.approach = approach;
  if (move.approach.needs_take_up()) {
    const auto [take_up_pan_us, take_up_tilt_us] = move.approach.take_up_us();
    link.move(take_up_pan_us, take_up_tilt_us);
    move.take_up = link.wait_until_settled(settle_timeout_s);
  }
  link.move(move.approach.pan.pulse_us, move.approach.tilt.pulse_us);
  move.settled = link.wait_until_settled(settle_timeout_s);
  return move;
}

}  // namespace pantilt::device
