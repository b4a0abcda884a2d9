// Tracking (tracking.hpp): the servos' pulses over time, the world-frame filter, pantilt's
// tracker, the hobby PID baseline and the loop that runs either.
#include "pantilt/capture/tracking.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"

namespace pantilt::capture {

// --- SlewingServo --------------------------------------------------------------------------

SlewingServo::SlewingServo(double at_us, double slew_us_per_s, double latency_s)
    : slew_us_per_s_(slew_us_per_s), latency_s_(latency_s) {
  if (!(slew_us_per_s > 0.0)) throw InputError("a servo's slew rate must be positive (us/s)");
  if (!(latency_s >= 0.0)) throw InputError("a servo's command latency must be at least 0 s");
  moves_.push_back(Move{-std::numeric_limits<double>::infinity(), at_us, at_us, 1.0});
}

void SlewingServo::command(double pulse_us, double now_s) {
  if (pulse_us == commanded_us()) return;
  const double start_s = now_s + latency_s_;
  const double from_us = pulse_at(start_s);
  const double direction = pulse_us > from_us ? 1.0 : pulse_us < from_us ? -1.0 : moves_.back().direction;
  moves_.push_back(Move{start_s, from_us, pulse_us, direction});
  // The last few seconds are enough for any frame's exposure time.
  while (moves_.size() > 2 && moves_[1].start_s < now_s - 10.0 && moves_[2].start_s < now_s - 10.0) moves_.erase(moves_.begin());
}

const SlewingServo::Move& SlewingServo::move_at(double t_s) const {
  for (auto m = moves_.rbegin(); m != moves_.rend(); ++m) {
    if (m->start_s <= t_s) return *m;
  }
  return moves_.front();
}

double SlewingServo::pulse_at(double t_s) const {
  const Move& m = move_at(t_s);
  const double travel_us = slew_us_per_s_ * std::max(0.0, t_s - m.start_s);
  const double distance_us = m.to_us - m.from_us;
  if (std::abs(distance_us) <= travel_us) return m.to_us;
  return m.from_us + std::copysign(travel_us, distance_us);
}

double SlewingServo::direction_at(double t_s) const { return move_at(t_s).direction; }

double SlewingServo::arrival_s() const {
  const Move& m = moves_.back();
  return m.start_s + std::abs(m.to_us - m.from_us) / slew_us_per_s_;
}

double SlewingServo::pulse_spread_us(double t_s, double sigma_s) const {
  const double at = pulse_at(t_s);
  return std::max(std::abs(pulse_at(t_s - sigma_s) - at), std::abs(pulse_at(t_s + sigma_s) - at));
}

JointAngles angles_moving(const PanTiltModel& model, double pan_us, double pan_direction, double tilt_us,
                          double tilt_direction) {
  return JointAngles{model.pan_servo.angle_rad(pan_us - pan_direction * model.pan_servo.backlash_us() / 2),
                     model.tilt_servo.angle_rad(tilt_us - tilt_direction * model.tilt_servo.backlash_us() / 2)};
}

// --- TargetFilter --------------------------------------------------------------------------

// The state is (position, velocity) in the world frame; between detections it moves at constant
// velocity with white acceleration of spectral density q = acceleration_sigma^2 (m^2/s^3), whose
// covariance over dt is q [dt^3/3 I, dt^2/2 I; dt^2/2 I, dt I]. A detection measures the position.
Eigen::Matrix<double, 6, 6> TargetFilter::predicted_covariance(double dt_s) const {
  Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
  f.topRightCorner<3, 3>() = dt_s * Eigen::Matrix3d::Identity();
  const double q = options_.acceleration_sigma * options_.acceleration_sigma;
  Eigen::Matrix<double, 6, 6> noise;
  const Eigen::Matrix3d i = Eigen::Matrix3d::Identity();
  noise << q * dt_s * dt_s * dt_s / 3 * i, q * dt_s * dt_s / 2 * i, q * dt_s * dt_s / 2 * i, q * dt_s * i;
  return f * covariance_ * f.transpose() + noise;
}

bool TargetFilter::update(const Eigen::Vector3d& point_m, const Eigen::Matrix3d& covariance, double t_s) {
  const auto start = [&] {
    state_ << point_m, Eigen::Vector3d::Zero();
    covariance_.setZero();
    covariance_.topLeftCorner<3, 3>() = covariance;
    const double s = options_.initial_speed_sigma_m_s;
    covariance_.bottomRightCorner<3, 3>() = s * s * Eigen::Matrix3d::Identity();
    time_s_ = t_s;
    started_ = true;
    return true;
  };
  if (!started_) return start();
  const double dt_s = std::max(0.0, t_s - time_s_);
  const Eigen::Matrix<double, 6, 6> p = predicted_covariance(dt_s);
  const Eigen::Vector3d predicted = position_at(t_s);
  const Eigen::Vector3d innovation = point_m - predicted;
  const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + covariance;
  const Eigen::LDLT<Eigen::Matrix3d> s_inverse(s);
  const double mahalanobis_squared = innovation.dot(s_inverse.solve(innovation));
  if (mahalanobis_squared > options_.restart_sigma * options_.restart_sigma) return start();
  const Eigen::Matrix<double, 6, 3> gain = s_inverse.solve(p.leftCols<3>().transpose()).transpose();
  state_.head<3>() = predicted;
  state_ += gain * innovation;
  Eigen::Matrix<double, 6, 6> kh = Eigen::Matrix<double, 6, 6>::Zero();
  kh.leftCols<3>() = gain;
  covariance_ = (Eigen::Matrix<double, 6, 6>::Identity() - kh) * p;
  covariance_ = 0.5 * (covariance_ + covariance_.transpose()).eval();
  time_s_ = t_s;
  return false;
}

Eigen::Vector3d TargetFilter::position_at(double t_s) const {
  return state_.head<3>() + state_.tail<3>() * (t_s - time_s_);
}

Eigen::Matrix3d TargetFilter::position_covariance_at(double t_s) const {
  return predicted_covariance(std::max(0.0, t_s - time_s_)).topLeftCorner<3, 3>();
}

// --- Tracker -------------------------------------------------------------------------------

Tracker::Tracker(const PanTiltModel& model, const TrackerOptions& options, double pan_us, double tilt_us, double now_s)
    : model_(model),
      options_(options),
      pixel_(options.pixel.value_or(model.camera.principal_point())),
      pan_(pan_us, options.slew_us_per_s, options.command_latency_s),
      tilt_(tilt_us, options.slew_us_per_s, options.command_latency_s),
      filter_(options.filter) {
  if (!(options.detection_sigma_px > 0.0)) throw InputError("tracker: the detection sigma must be positive (px)");
  if (!(options.dead_zone_us >= 0.0)) throw InputError("tracker: the dead zone must be at least 0 us");
  if (!(options.default_range_m > 0.0)) throw InputError("tracker: the default range must be positive (m)");
  (void)now_s;
}

JointAngles Tracker::pose_at(double t_s) const {
  return angles_moving(model_, pan_.pulse_at(t_s), pan_.direction_at(t_s), tilt_.pulse_at(t_s), tilt_.direction_at(t_s));
}

JointAngles Tracker::exposure_pose(double t_s) const {
  if (options_.exposure_s <= 0.0) return pose_at(t_s);
  // The mean over five instants across the exposure (the stamp is its middle).
  constexpr int kInstants = 5;
  JointAngles mean;
  for (int k = 0; k < kInstants; ++k) {
    const JointAngles at = pose_at(t_s + options_.exposure_s * ((k + 0.5) / kInstants - 0.5));
    mean.pan_rad += at.pan_rad / kInstants;
    mean.tilt_rad += at.tilt_rad / kInstants;
  }
  return mean;
}

std::pair<Eigen::Vector3d, Eigen::Matrix3d> Tracker::world_point(const Detection& seen, double t_s) const {
  const Eigen::Vector3d along = model_.camera.ray(seen.pixel_px).normalized();
  double range_m = options_.default_range_m;
  double along_sigma_m = options_.default_range_m;
  if (seen.depth_m) {
    range_m = *seen.depth_m / along.z();
    along_sigma_m = 0.01 * range_m;
  } else if (seen.range_m) {
    range_m = *seen.range_m;
    along_sigma_m = options_.range_sigma_fraction * range_m;
  }
  // Across the ray: the detector's noise and the pose's own (the settling scatter), in metres at the range.
  const double focal_px = 0.5 * (model_.camera.fx + model_.camera.fy);
  const double gain = 0.5 * (model_.pan_servo.gain_rad_per_us() + model_.tilt_servo.gain_rad_per_us());
  // The pose's own: the settling scatter, and while a servo moves, how far it moves within the
  // latency's uncertainty.
  const double pose_us = std::hypot(options_.settle_sigma_us, std::hypot(pan_.pulse_spread_us(t_s, options_.latency_sigma_s),
                                                                         tilt_.pulse_spread_us(t_s, options_.latency_sigma_s)));
  const double across_rad = std::hypot(options_.detection_sigma_px / focal_px, pose_us * gain);
  const double across_sigma_m = range_m * across_rad;
  const Eigen::Matrix3d on_ray = along * along.transpose();
  const Eigen::Matrix3d camera_covariance = across_sigma_m * across_sigma_m * (Eigen::Matrix3d::Identity() - on_ray) +
                                            along_sigma_m * along_sigma_m * on_ray;
  const JointAngles at = exposure_pose(t_s);
  const Eigen::Vector3d origin = model_.world_from_camera(Eigen::Vector3d::Zero(), at.pan_rad, at.tilt_rad);
  Eigen::Matrix3d rotation;
  for (int k = 0; k < 3; ++k) {
    rotation.col(k) = model_.world_from_camera(Eigen::Vector3d::Unit(k), at.pan_rad, at.tilt_rad) - origin;
  }
  return {model_.world_from_camera(range_m * along, at.pan_rad, at.tilt_rad),
          rotation * camera_covariance * rotation.transpose()};
}

TrackCommand Tracker::step(const std::optional<Detection>& seen, double exposed_s, double now_s) {
  if (!std::isfinite(exposed_s)) exposed_s = now_s - options_.camera_latency_s;
  if (std::isfinite(last_exposed_s_) && exposed_s > last_exposed_s_) {
    const double dt = exposed_s - last_exposed_s_;
    frame_period_s_ = frame_period_s_ == 0.0 ? dt : 0.8 * frame_period_s_ + 0.2 * dt;
  }
  last_exposed_s_ = exposed_s;
  if (seen) {
    const auto [point, covariance] = world_point(*seen, exposed_s);
    const bool restarted = filter_.update(point, covariance, exposed_s);
    return aim_at(now_s, restarted ? "restarted" : "tracking");
  }
  if (!filter_.started()) return TrackCommand{false, pan_.commanded_us(), tilt_.commanded_us(), "waiting"};
  if (exposed_s - filter_.last_update_s() < options_.coast_s) return aim_at(now_s, "coasting");
  return TrackCommand{false, pan_.commanded_us(), tilt_.commanded_us(), "lost"};
}

TrackCommand Tracker::aim_at(double now_s, const std::string& state) {
  TrackCommand held{false, pan_.commanded_us(), tilt_.commanded_us(), state};
  AimOptions aim_options;
  aim_options.solver = options_.solver;
  aim_options.pixel = pixel_;
  aim_options.from = pose_at(now_s);
  // The estimate as the servos should see it: its velocity counts when it is significant
  // across the line of sight (beyond 2 sigma), else the target is taken as still (a still
  // target's velocity estimate is noise, and leading by it would hunt). The dead zone is the
  // options' (the servos' settling, the pulse step) or 2 sigma of the position across the line
  // of sight, as an angle, whichever is larger (each move redraws the servo's settling: moves
  // below the dead zone would only add commands, even for a moving target).
  const Eigen::Vector3d eye = model_.world_from_camera(Eigen::Vector3d::Zero(), aim_options.from.pan_rad, aim_options.from.tilt_rad);
  const Eigen::Vector3d sight = filter_.position_at(filter_.last_update_s()) - eye;
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - sight.normalized() * sight.normalized().transpose();
  const auto across_sigma = [&](const Eigen::Matrix3d& covariance) { return std::sqrt((across * covariance * across).trace() / 2); };
  const bool moving = (across * filter_.velocity_m_s()).norm() > 2.0 * across_sigma(filter_.velocity_covariance());
  const double across_sigma_rad = across_sigma(filter_.position_covariance_at(filter_.last_update_s())) / sight.norm();
  const auto target_at = [&](double t_s) { return filter_.position_at(moving ? t_s : filter_.last_update_s()); };
  // Aim where the target will be when the first frame after the move has landed is exposed
  // (the camera sees the aim then): the command's latency and the slew ahead.
  const double start_s = now_s + options_.command_latency_s;
  double lead_s = start_s;
  AimResult aimed;
  for (int pass = 0; pass < 2; ++pass) {
    aimed = aim(model_, target_at(lead_s), aim_options);
    if (aimed.status != AimStatus::ok) {
      held.state = "out of reach";
      return held;
    }
    const double slew_s = std::max(std::abs(aimed.pan_us - pan_.commanded_us()), std::abs(aimed.tilt_us - tilt_.commanded_us())) /
                          options_.slew_us_per_s;
    lead_s = start_s + slew_s;
    // The first exposure after the landing: the frame that sees this aim.
    if (frame_period_s_ > 0.0) lead_s = last_exposed_s_ + std::ceil((lead_s - last_exposed_s_) / frame_period_s_) * frame_period_s_;
  }
  // Each servo: where it will stand (its last command, landed from its last side) against the
  // angle wanted; within the dead zone it is left alone, else it is sent to the pulse that lands
  // there from the side it must move to (a reversal commands the other side of the backlash).
  const auto servo_pulse = [&](const ServoMap& map, const SlewingServo& servo, double wanted_rad, bool& moved) {
    const double now_us = servo.commanded_us();
    const double direction = servo.direction_at(std::numeric_limits<double>::infinity());
    const double standing_rad = map.angle_rad(now_us - direction * map.backlash_us() / 2);
    const double slope = map.slope_rad_per_us(now_us);
    const double off_us = (wanted_rad - standing_rad) / slope;
    if (std::abs(off_us) <= std::max(options_.dead_zone_us, 2.0 * across_sigma_rad / slope)) return now_us;
    moved = true;
    const double side = off_us > 0.0 ? 1.0 : -1.0;
    return std::clamp(quantise_pulse_us(map.pulse_us(wanted_rad) + side * map.backlash_us() / 2), map.min_us(), map.max_us());
  };
  bool moved = false;
  const double pan_us = servo_pulse(model_.pan_servo, pan_, aimed.pan_rad, moved);
  const double tilt_us = servo_pulse(model_.tilt_servo, tilt_, aimed.tilt_rad, moved);
  if (!moved) {
    if (state == "tracking") held.state = "still";
    return held;
  }
  pan_.command(pan_us, now_s);
  tilt_.command(tilt_us, now_s);
  return TrackCommand{true, pan_us, tilt_us, state};
}

// --- PixelPid ------------------------------------------------------------------------------

PixelPid::PixelPid(const PanTiltModel& model, const PidGains& pan, const PidGains& tilt, std::optional<Eigen::Vector2d> pixel,
                   double pan_us, double tilt_us)
    : model_(model), gains_{pan, tilt}, pixel_(pixel.value_or(model.camera.principal_point())), pulse_us_{pan_us, tilt_us} {
  // Which way each servo moves its image axis (a user finds the signs by trying): at rest, a
  // point 2 m along the optical axis.
  const Eigen::Matrix2d j = pixel_per_pulse(model, Eigen::Vector3d(0, 0, 2), model.pan_servo.rest_us(), model.tilt_servo.rest_us());
  sign_[0] = j(0, 0) > 0.0 ? -1.0 : 1.0;  // pan moves u
  sign_[1] = j(1, 1) > 0.0 ? -1.0 : 1.0;  // tilt moves v
}

TrackCommand PixelPid::step(const std::optional<Detection>& seen, double exposed_s, double now_s) {
  if (!std::isfinite(exposed_s)) exposed_s = now_s;
  if (!seen) return TrackCommand{false, pulse_us_[0], pulse_us_[1], "lost"};
  const Eigen::Vector2d error = seen->pixel_px - pixel_;
  const double dt = std::isfinite(last_s_) ? exposed_s - last_s_ : 0.0;
  last_s_ = exposed_s;
  const ServoMap* maps[2] = {&model_.pan_servo, &model_.tilt_servo};
  bool moved = false;
  for (int axis = 0; axis < 2; ++axis) {
    const PidGains& g = gains_[axis];
    double derivative = 0.0;
    if (dt > 0.0) {
      integral_[axis] += error[axis] * dt;
      derivative = (error[axis] - last_error_[axis]) / dt;
    }
    last_error_[axis] = error[axis];
    const double output_us = g.kp * error[axis] + g.ki * integral_[axis] + g.kd * derivative;
    const double pulse_us =
        std::clamp(quantise_pulse_us(pulse_us_[axis] + sign_[axis] * output_us), maps[axis]->min_us(), maps[axis]->max_us());
    moved = moved || pulse_us != pulse_us_[axis];
    pulse_us_[axis] = pulse_us;
  }
  return TrackCommand{moved, pulse_us_[0], pulse_us_[1], moved ? "tracking" : "still"};
}

// --- the loop ------------------------------------------------------------------------------

int run_tracking(device::ServoLink& link, Camera& camera, const Detector& detect, TrackController& controller,
                 const TrackLoopOptions& options) {
  if (!(options.duration_s > 0.0)) throw InputError("tracking: the duration must be positive");
  const double end_s = link.now_s() + options.duration_s;
  int frames = 0;
  while (link.now_s() < end_s) {
    if (options.cancelled && options.cancelled()) break;
    TrackSample sample;
    const CapturedFrame frame = camera.grab();  // waits for the camera's next frame
    sample.now_s = link.now_s();
    sample.exposed_s = frame.time_s;
    sample.seen = detect(frame);
    sample.command = controller.step(sample.seen, frame.time_s, sample.now_s);
    if (sample.command.move) link.move(sample.command.pan_us, sample.command.tilt_us);
    ++frames;
    if (options.on_sample) options.on_sample(sample);
  }
  return frames;
}

// --- the latency ---------------------------------------------------------------------------

namespace {
/// How much two frames differ where they differ most: the largest mean absolute difference of
/// grey level over 16 x 16 pixel blocks (a small thing moving shows; noise spread evenly does not).
double image_change(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference, grey, blocks;
  cv::absdiff(a, b, difference);
  cv::cvtColor(difference, grey, cv::COLOR_BGR2GRAY);
  cv::resize(grey, blocks, cv::Size(std::max(1, grey.cols / 16), std::max(1, grey.rows / 16)), 0, 0, cv::INTER_AREA);
  double largest = 0.0;
  cv::minMaxLoc(blocks, nullptr, &largest);
  return largest;
}
}  // namespace

LatencyMeasurement measure_latency(device::ServoLink& link, Camera& camera, double step_us, double timeout_s) {
  if (!(std::abs(step_us) >= 1.0)) throw InputError("latency: the step must be at least 1 us");
  LatencyMeasurement out;
  const device::ServoStatus rest = link.wait_until_settled(10.0);
  // At rest: the image's own change from frame to frame (noise, flicker), and the frame rate.
  CapturedFrame last = camera.grab();
  double noise = 0.0, first_s = std::isfinite(last.time_s) ? last.time_s : link.now_s(), last_s = first_s;
  constexpr int kRestFrames = 8;
  for (int k = 0; k < kRestFrames; ++k) {
    CapturedFrame frame = camera.grab();
    noise = std::max(noise, image_change(frame.color, last.color));
    last_s = std::isfinite(frame.time_s) ? frame.time_s : link.now_s();
    last = std::move(frame);
  }
  out.frame_period_s = (last_s - first_s) / kRestFrames;
  out.stamped = std::isfinite(last.time_s);
  const double threshold = std::max(3.0 * noise, 1.0);
  const double pan_us = std::clamp(rest.target_pan_us + step_us, link.limits().pan_min_us, link.limits().pan_max_us);
  const double command_s = link.now_s();
  link.move(pan_us, rest.target_tilt_us);
  std::optional<double> moved_s;
  while (!moved_s && link.now_s() - command_s < timeout_s) {
    const CapturedFrame frame = camera.grab();
    ++out.frames;
    if (image_change(frame.color, last.color) > threshold) moved_s = out.stamped ? frame.time_s : link.now_s();
  }
  link.move(rest.target_pan_us, rest.target_tilt_us);
  link.wait_until_settled(10.0);
  if (!moved_s) {
    throw Error("latency: no frame changed within " + std::to_string(timeout_s) + " s of moving the pan servo " +
                std::to_string(step_us) + " us: is it moving, and does the camera see something that is not uniform?");
  }
  out.command_to_motion_s = *moved_s - command_s;
  return out;
}

}  // namespace pantilt::capture
