// The synthetic rig for tracking (sim_tracking.hpp): the slewing board, the target's motion, the
// camera that renders it.
#include "pantilt/capture/sim_tracking.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>


#include "pantilt/capture/targets.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/io/number_format.hpp"

namespace pantilt::capture {
namespace {
constexpr double kPi = 3.14159265358979323846;
double rad(double deg) { return deg * kPi / 180.0; }
}  // namespace

// --- the board -----------------------------------------------------------------------------

SimSlewingBoard::SimSlewingBoard(const sim::Scenario& scenario, double slew_us_per_s, double command_latency_s,
                                 std::uint64_t part)
    : scenario_(scenario),
      pan_(scenario.truth.pan_servo.rest_us(), slew_us_per_s, command_latency_s),
      tilt_(scenario.truth.tilt_servo.rest_us(), slew_us_per_s, command_latency_s),
      rng_(sim::stream(scenario.seed, part)) {
  // Power-on: angle zero exactly (the first move's settling replaces it).
  const double inf = std::numeric_limits<double>::infinity();
  pan_settles_.push_back(Settle{-inf, scenario.pan_behaviour.backlash_us / 2});
  tilt_settles_.push_back(Settle{-inf, scenario.tilt_behaviour.backlash_us / 2});
}

void SimSlewingBoard::command(const sim::ServoBehaviour& behaviour, SlewingServo& servo, std::vector<Settle>& settles,
                              double pulse_us) {
  if (pulse_us == servo.commanded_us()) return;  // a servo not moved holds
  servo.command(pulse_us, clock_s_);
  const double offset_us = sim::uniform(rng_, -behaviour.deadband_us / 2, behaviour.deadband_us / 2) + sim::normal(rng_, behaviour.jitter_us);
  settles.push_back(Settle{clock_s_ + servo.latency_s(), offset_us});
}

void SimSlewingBoard::move(double pan_us, double tilt_us) {
  const device::ServoLimits& l = limits_;
  if (!(pan_us >= l.pan_min_us && pan_us <= l.pan_max_us && tilt_us >= l.tilt_min_us && tilt_us <= l.tilt_max_us)) {
    throw device::DeviceError("the simulated board refuses pan " + io::shortest_decimal(pan_us) + " us, tilt " +
                              io::shortest_decimal(tilt_us) + " us: outside its limits");
  }
  const double pan_before = pan_.commanded_us(), tilt_before = tilt_.commanded_us();
  command(scenario_.pan_behaviour, pan_, pan_settles_, quantise_pulse_us(pan_us));
  command(scenario_.tilt_behaviour, tilt_, tilt_settles_, quantise_pulse_us(tilt_us));
  if (pan_.commanded_us() != pan_before || tilt_.commanded_us() != tilt_before) ++moves_;
}

device::ServoStatus SimSlewingBoard::status() {
  device::ServoStatus s;
  s.pan_us = pan_.pulse_at(clock_s_);
  s.tilt_us = tilt_.pulse_at(clock_s_);
  s.target_pan_us = pan_.commanded_us();
  s.target_tilt_us = tilt_.commanded_us();
  s.settled = clock_s_ >= std::max(pan_.arrival_s(), tilt_.arrival_s());
  s.attached = true;
  return s;
}

device::ServoStatus SimSlewingBoard::wait_until_settled(double timeout_s) {
  const double arrival_s = std::max(pan_.arrival_s(), tilt_.arrival_s());
  if (arrival_s - clock_s_ > timeout_s) {
    clock_s_ += timeout_s;
    throw device::DeviceError("the simulated board's servos did not settle within " + io::shortest_decimal(timeout_s) + " s");
  }
  clock_s_ = std::max(clock_s_, arrival_s);
  return status();
}

void SimSlewingBoard::wait_s(double seconds) {
  if (seconds > 0.0) clock_s_ += seconds;
}

double SimSlewingBoard::true_angle(const ServoMap& map, const sim::ServoBehaviour& behaviour, const SlewingServo& servo,
                                   const std::vector<Settle>& settles, double t_s) const {
  double offset_us = settles.front().offset_us;
  for (auto s = settles.rbegin(); s != settles.rend(); ++s) {
    if (s->start_s <= t_s) {
      offset_us = s->offset_us;
      break;
    }
  }
  return map.angle_rad(servo.pulse_at(t_s) - servo.direction_at(t_s) * behaviour.backlash_us / 2 + offset_us);
}

JointAngles SimSlewingBoard::true_angles_at(double t_s) {
  return JointAngles{true_angle(scenario_.truth.pan_servo, scenario_.pan_behaviour, pan_, pan_settles_, t_s),
                     true_angle(scenario_.truth.tilt_servo, scenario_.tilt_behaviour, tilt_, tilt_settles_, t_s)};
}

// --- the target ----------------------------------------------------------------------------

Eigen::Vector2d TargetMotion::angles_deg_at(double t_s) const {
  const Eigen::Vector2d start(azimuth_deg, elevation_deg);
  const Eigen::Vector2d heading(std::cos(rad(heading_deg)), std::sin(rad(heading_deg)));
  switch (kind) {
    case Kind::still: return start;
    case Kind::step: return t_s < at_s ? start : Eigen::Vector2d(start + Eigen::Vector2d(step_deg, 0.0));
    case Kind::constant: return start + rate_deg_s * std::max(0.0, t_s - at_s) * heading;
    case Kind::stops: return start + rate_deg_s * std::clamp(t_s - at_s, 0.0, std::max(0.0, stop_s - at_s)) * heading;
    case Kind::sinusoid: return start + Eigen::Vector2d(amplitude_deg * std::sin(2 * kPi * t_s / period_s), 0.0);
    case Kind::random_walk: {
      // Three sinusoids an axis, 0.05-0.3 Hz, random phases: a smooth wander of about the amplitude.
      sim::Rng rng = sim::stream(seed, 73);
      Eigen::Vector2d at = start;
      for (int axis = 0; axis < 2; ++axis) {
        for (int k = 0; k < 3; ++k) {
          const double hz = sim::uniform(rng, 0.05, 0.3);
          const double phase = sim::uniform(rng, 0.0, 2 * kPi);
          at[axis] += amplitude_deg / std::sqrt(3.0) * (std::sin(2 * kPi * hz * t_s + phase) - std::sin(phase)) * (axis == 0 ? 1.0 : 0.5);
        }
      }
      return at;
    }
  }
  return start;
}

Eigen::Vector3d TargetMotion::position_at(double t_s) const {
  const Eigen::Vector2d a = angles_deg_at(t_s);
  const double azimuth = rad(a.x()), elevation = rad(a.y());
  // The world frame is OpenCV's camera frame at rest: x right, y down, z forward.
  return range_m * Eigen::Vector3d(std::cos(elevation) * std::sin(azimuth), -std::sin(elevation),
                                   std::cos(elevation) * std::cos(azimuth));
}

TargetMotion target_motion(const std::string& spec) {
  const std::size_t colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  std::optional<double> value;
  if (colon != std::string::npos) {
    const std::string text = spec.substr(colon + 1);
    if (io::is_decimal_number(text)) value = std::stod(text);
    if (!value) throw InputError("target motion '" + spec + "': '" + spec.substr(colon + 1) + "' is not a number");
  }
  TargetMotion m;
  m.at_s = 1.0;
  if (kind == "still") {
    m.kind = TargetMotion::Kind::still;
  } else if (kind == "step") {
    m.kind = TargetMotion::Kind::step;
    m.step_deg = value.value_or(20.0);
    m.azimuth_deg = -m.step_deg / 2;
  } else if (kind == "constant" || kind == "stops") {
    m.kind = kind == "constant" ? TargetMotion::Kind::constant : TargetMotion::Kind::stops;
    m.rate_deg_s = value.value_or(10.0);
    m.azimuth_deg = -std::min(20.0, 2.0 * std::abs(m.rate_deg_s)) * (m.rate_deg_s < 0 ? -1.0 : 1.0);
    m.stop_s = m.at_s + 2.0 * std::abs(m.azimuth_deg / m.rate_deg_s);
  } else if (kind == "sinusoid") {
    m.kind = TargetMotion::Kind::sinusoid;
    m.amplitude_deg = value.value_or(10.0);
  } else if (kind == "random") {
    m.kind = TargetMotion::Kind::random_walk;
    m.amplitude_deg = value.value_or(10.0);
  } else {
    throw InputError("target motion '" + spec + "': choose still, step[:DEG], constant[:DEG_PER_S], stops[:DEG_PER_S], "
                     "sinusoid[:DEG] or random[:DEG]");
  }
  return m;
}

// --- the camera ----------------------------------------------------------------------------

SimTargetCamera::SimTargetCamera(const sim::Scenario& scenario, TruePoseSource& poses, const TargetMotion& motion,
                                 const SimTargetOptions& options)
    : scenario_(scenario),
      poses_(poses),
      start_s_(poses.now_s()),
      motion_(motion),
      options_(options),
      rng_(sim::stream(scenario.seed, options.part)) {
  if (!(options.fps > 0.0)) throw InputError("the simulated camera's frame rate must be positive");
  if (!(options.latency_s >= 0.0)) throw InputError("the simulated camera's latency must be at least 0 s");
  if (!(options.exposure_s >= 0.0 && options.exposure_s <= 2.0 * options.latency_s + 1e-12 && options.exposure_s < 1.0 / options.fps)) {
    throw InputError("the simulated camera's exposure must be 0 or more, at most twice its latency (a frame arrives after its "
                     "exposure ends) and shorter than a frame");
  }
}

std::string SimTargetCamera::description() const {
  return "simulated target camera (" + io::shortest_decimal(options_.fps) + " fps, " + io::shortest_decimal(options_.latency_s * 1e3) +
         " ms latency)";
}

CapturedFrame SimTargetCamera::grab() {
  const double period_s = 1.0 / options_.fps;
  const double now_s = poses_.now_s();
  // The newest frame not yet handed over, waited for if it has not arrived.
  frame_ = std::max(frame_ + 1, long(std::ceil((now_s - start_s_ - options_.latency_s) / period_s - 1e-9)));
  const double exposed_s = start_s_ + double(frame_) * period_s;
  poses_.wait_s(exposed_s + options_.latency_s - now_s);

  const PinholeCamera& camera = scenario_.truth.camera;
  TargetTruth truth;
  truth.exposed_s = exposed_s;
  truth.pose = poses_.true_angles_at(exposed_s);
  const Eigen::Vector3d p =
      scenario_.truth.camera_from_world(motion_.position_at(exposed_s - start_s_), truth.pose.pan_rad, truth.pose.tilt_rad);
  if (p.z() > 0.05) {
    const Eigen::Vector2d uv = camera.project(p);
    if (uv.x() >= 0 && uv.y() >= 0 && uv.x() <= camera.width - 1 && uv.y() <= camera.height - 1) truth.pixel_px = uv;
  }
  CapturedFrame frame;
  frame.time_s = exposed_s;
  const cv::Mat background(camera.height, camera.width, CV_8UC3, cv::Scalar(128, 128, 128));
  const Eigen::Vector2d noise(sim::normal(rng_, options_.detection_sigma_px), sim::normal(rng_, options_.detection_sigma_px));
  if (options_.exposure_s <= 0.0) {
    frame.color = background.clone();
    draw_target(frame.color, exposed_s, truth.pose, noise);
  } else {
    // The exposure's motion blur: the mean of the target drawn at five instants across it, each
    // at the true pose then (the stamp is the exposure's middle).
    constexpr int kInstants = 5;
    cv::Mat sum = cv::Mat::zeros(camera.height, camera.width, CV_32FC3);
    for (int k = 0; k < kInstants; ++k) {
      const double t = exposed_s + options_.exposure_s * ((k + 0.5) / kInstants - 0.5);
      cv::Mat layer = background.clone();
      draw_target(layer, t, poses_.true_angles_at(t), noise);
      cv::accumulate(layer, sum);
    }
    sum.convertTo(frame.color, CV_8UC3, 1.0 / kInstants);
  }
  truth_.push_back(truth);
  return frame;
}

Detector SimTargetCamera::detector(const PinholeCamera& camera) const {
  if (options_.marker_id >= 0) return aruco_detector("4X4_50", options_.marker_id, options_.diameter_m, camera);
  return blob_detector(cv::Scalar(0, 0, 150), cv::Scalar(90, 90, 255), options_.diameter_m, camera);
}

void SimTargetCamera::draw_target(cv::Mat& image, double t_s, const JointAngles& pose, const Eigen::Vector2d& noise_px) const {
  const Eigen::Vector3d world = motion_.position_at(t_s - start_s_);
  if (options_.marker_id >= 0) {
    draw_marker(image, world, pose, noise_px);
    return;
  }
  const PinholeCamera& camera = scenario_.truth.camera;
  const Eigen::Vector3d p = scenario_.truth.camera_from_world(world, pose.pan_rad, pose.tilt_rad);
  if (p.z() <= 0.05) return;
  const Eigen::Vector2d uv = camera.project(p);
  const double radius_px = camera.fx * options_.diameter_m / 2 / p.norm();
  if (uv.x() < -radius_px || uv.y() < -radius_px || uv.x() > camera.width + radius_px || uv.y() > camera.height + radius_px) return;
  constexpr int kShift = 8;  // sub-pixel drawing: 1/256 px
  const Eigen::Vector2d drawn = (uv + noise_px) * (1 << kShift);
  cv::circle(image, cv::Point(int(std::lround(drawn.x())), int(std::lround(drawn.y()))),
             int(std::lround(radius_px * (1 << kShift))), cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_AA, kShift);
}

void SimTargetCamera::draw_marker(cv::Mat& image, const Eigen::Vector3d& centre_world, const JointAngles& pose,
                                  const Eigen::Vector2d& noise_px) const {
  // The marker (4 x 4 bits and a black border: 6 modules of 20 px) in a white margin of one module.
  const cv::Mat marker = marker_image("4X4_50", options_.marker_id, 120, 20);
  // Facing the camera: its plane across the line of sight, upright in the world.
  const PanTiltModel& truth = scenario_.truth;
  const Eigen::Vector3d eye = truth.world_from_camera(Eigen::Vector3d::Zero(), pose.pan_rad, pose.tilt_rad);
  const Eigen::Vector3d n = (centre_world - eye).normalized();
  const Eigen::Vector3d right = Eigen::Vector3d::UnitY().cross(n).normalized();
  const Eigen::Vector3d down = n.cross(right);
  const double h = options_.diameter_m / 2 * 8.0 / 6.0;  // the margin's half side
  const Eigen::Vector3d corners[4] = {centre_world - h * right - h * down, centre_world + h * right - h * down,
                                      centre_world + h * right + h * down, centre_world - h * right + h * down};
  std::vector<cv::Point2f> to;
  for (const Eigen::Vector3d& c : corners) {
    const Eigen::Vector3d in_camera = truth.camera_from_world(c, pose.pan_rad, pose.tilt_rad);
    if (in_camera.z() < 0.05) return;
    const Eigen::Vector2d uv = truth.camera.project(in_camera) + noise_px;
    to.emplace_back(float(uv.x()), float(uv.y()));
  }
  const cv::Rect box = cv::boundingRect(to) & cv::Rect(0, 0, image.cols, image.rows);
  if (box.area() == 0) return;
  const float last = float(marker.cols) - 0.5f;
  const std::vector<cv::Point2f> from = {{-0.5f, -0.5f}, {last, -0.5f}, {last, last}, {-0.5f, last}};
  for (cv::Point2f& p : to) p -= cv::Point2f(float(box.x), float(box.y));
  cv::Mat roi = image(box);
  cv::warpPerspective(marker, roi, cv::getPerspectiveTransform(from, to), box.size(), cv::INTER_LINEAR, cv::BORDER_TRANSPARENT);
}

double pointing_error_rad(const PanTiltModel& truth, const JointAngles& pose, const Eigen::Vector2d& pixel,
                          const Eigen::Vector3d& target_world_m) {
  const Eigen::Vector3d centre = truth.world_from_camera(Eigen::Vector3d::Zero(), pose.pan_rad, pose.tilt_rad);
  const Eigen::Vector3d ray = truth.world_from_camera(truth.camera.ray(pixel), pose.pan_rad, pose.tilt_rad) - centre;
  const Eigen::Vector3d to_target = target_world_m - centre;
  return std::atan2(ray.cross(to_target).norm(), ray.dot(to_target));
}

// --- a run and its figures -------------------------------------------------------------------

SimTrackingRun run_sim_tracking(const sim::Scenario& scenario, const TargetMotion& motion, TrackController& controller,
                                const PinholeCamera& camera_model, const SimTrackingOptions& options) {
  SimSlewingBoard board(scenario, options.slew_us_per_s, options.command_latency_s);
  SimTargetCamera camera(scenario, board, motion, options.camera);
  SimTrackingRun run;
  TrackLoopOptions loop;
  loop.duration_s = options.duration_s;
  loop.on_sample = [&run](const TrackSample& sample) { run.samples.push_back(sample); };
  run_tracking(board, camera, camera.detector(camera_model), controller, loop);
  run.truth = camera.truth();
  run.moves = board.moves();
  run.pixel_px = controller.pixel_px();
  run.start_s = camera.start_s();
  run.motion = motion;
  run.true_model = scenario.truth;
  return run;
}

namespace {
template <typename F>
double rms_over(const std::vector<TargetTruth>& truth, double from_s, double to_s, F&& error) {
  double sum = 0.0;
  int n = 0;
  for (const TargetTruth& t : truth) {
    if (t.exposed_s < from_s || t.exposed_s >= to_s) continue;
    const double e = error(t);
    sum += e * e;
    ++n;
  }
  return n == 0 ? std::nan("") : std::sqrt(sum / n);
}
}  // namespace

double SimTrackingRun::rms_px(double from_s, double to_s) const {
  const double lost = 0.5 * std::hypot(true_model.camera.width, true_model.camera.height);
  return rms_over(truth, from_s, to_s, [&](const TargetTruth& t) { return t.pixel_px ? (*t.pixel_px - pixel_px).norm() : lost; });
}

double SimTrackingRun::rms_deg(double from_s, double to_s) const {
  return rms_over(truth, from_s, to_s, [&](const TargetTruth& t) {
    return pointing_error_rad(true_model, t.pose, pixel_px, motion.position_at(t.exposed_s - start_s)) * 180.0 / kPi;
  });
}

double SimTrackingRun::mean_u_px(double from_s, double to_s) const {
  double sum = 0.0;
  int n = 0;
  for (const TargetTruth& t : truth) {
    if (t.exposed_s >= from_s && t.exposed_s < to_s && t.pixel_px) {
      sum += t.pixel_px->x() - pixel_px.x();
      ++n;
    }
  }
  return n == 0 ? std::nan("") : sum / n;
}

double SimTrackingRun::commands_per_s(double from_s, double to_s) const {
  int n = 0;
  for (const TrackSample& s : samples) n += s.command.move && s.now_s >= from_s && s.now_s < to_s ? 1 : 0;
  return n / (to_s - from_s);
}

double SimTrackingRun::overshoot_deg() const {
  double worst = 0.0;
  for (const TargetTruth& t : truth) {
    if (t.exposed_s < motion.at_s) continue;
    // Beyond the target in the step's direction (+azimuth): the target left of the pixel.
    const bool beyond = t.pixel_px && t.pixel_px->x() < pixel_px.x();
    if (beyond) worst = std::max(worst, pointing_error_rad(true_model, t.pose, pixel_px, motion.position_at(t.exposed_s - start_s)) * 180.0 / kPi);
  }
  return worst;
}

double SimTrackingRun::settling_s() const {
  std::optional<double> settled_s;
  for (const TargetTruth& t : truth) {
    if (t.exposed_s < motion.at_s) continue;
    const double e = pointing_error_rad(true_model, t.pose, pixel_px, motion.position_at(t.exposed_s - start_s)) * 180.0 / kPi;
    if (e > 0.02 * std::abs(motion.step_deg)) {
      settled_s.reset();
    } else if (!settled_s) {
      settled_s = t.exposed_s - motion.at_s;
    }
  }
  return settled_s.value_or(std::nan(""));
}

}  // namespace pantilt::capture
