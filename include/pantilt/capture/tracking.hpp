/// @file tracking.hpp
/// Keeping a moving target on a chosen pixel (pt_track, Python's Tracker; docs/tracking.md).
///
/// The hobby way is a PID loop per axis on the pixel error (PixelPid, kept as the baseline). It
/// sees the camera's own motion as the target's, and lags, overshoots and hunts. pantilt has the
/// rig's model, so each detection becomes a point in the world frame, taken with the pose the
/// rig had when the frame was exposed (the board's pulses over time: each command starts to move
/// its servo after a latency and slews there at the servo's speed: SlewingServo). The point is
/// filtered there (position and velocity: TargetFilter), so a turn of the camera never looks like
/// motion of the target; the command aims, through the IK, at where the target will be when the
/// move completes (the latency and the slew time ahead), and lands as the model's backlash says
/// (a reversal commands the other side of the backlash). A move smaller than a dead zone (the
/// servos' settling scatter and the pulse step) is not sent, so a still target gets no commands.
/// A lost target is coasted on its prediction for a while, then held; a detection far from the
/// prediction (a jump, re-acquisition) restarts the filter there.
///
/// Conventions: the world frame is the camera at rest (the model's); time is the board's clock
/// (ServoLink::now_s), frames stamped with their exposure time on it (CapturedFrame::time_s).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/capture/camera.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/device/servo_link.hpp"

namespace pantilt::capture {

/// A hobby servo's pulse over time as a command moves it: `latency_s` after the command it
/// starts from where it is then, and moves at `slew_us_per_s` to the command (a hobby servo
/// turns 60 deg in 0.1-0.2 s: about 3000-6700 us/s at 0.09 deg/us). Commands come in time order.
class SlewingServo {
 public:
  SlewingServo(double at_us, double slew_us_per_s, double latency_s);
  /// Commands `pulse_us` at `now_s`; the same pulse again does nothing.
  void command(double pulse_us, double now_s);
  /// Where the servo is at `t_s` (any time since the last few seconds' commands).
  double pulse_at(double t_s) const;
  /// +1 when the servo last moved (or is moving) up at `t_s`, -1 down (backlash's side).
  double direction_at(double t_s) const;
  /// When the last command is reached.
  double arrival_s() const;
  /// How far the pulse may be from pulse_at(t_s) when the time is known only to +-`sigma_s`
  /// (a latency that varies): the larger of its moves over that time before and after.
  double pulse_spread_us(double t_s, double sigma_s) const;
  double commanded_us() const { return moves_.back().to_us; }
  double slew_us_per_s() const { return slew_us_per_s_; }
  double latency_s() const { return latency_s_; }

 private:
  struct Move {
    double start_s;  ///< when it starts moving
    double from_us;
    double to_us;
    double direction;
  };
  const Move& move_at(double t_s) const;
  std::vector<Move> moves_;
  double slew_us_per_s_;
  double latency_s_;
};

/// The joint angles `model` says the servos are at when they stand at these pulses, each
/// having last moved in `direction` (+1 up, -1 down): backlash_us / 2 short of the pulse.
JointAngles angles_moving(const PanTiltModel& model, double pan_us, double pan_direction, double tilt_us,
                          double tilt_direction);

struct TargetFilterOptions {
  /// The target's acceleration, white noise (m/s^2 per sqrt(Hz)): how fast it may change speed.
  double acceleration_sigma = 0.3;
  /// A detection more than this many sigma from the prediction (Mahalanobis) restarts the
  /// filter there: a jump, or the target found again.
  double restart_sigma = 8.0;
  /// The speed a new target may have, 1 sigma per axis, m/s.
  double initial_speed_sigma_m_s = 1.0;
};

/// A target's position and velocity in the world frame: a constant-velocity Kalman filter over
/// detections that are points with a covariance (a ray's is long along it).
class TargetFilter {
 public:
  explicit TargetFilter(const TargetFilterOptions& options = {}) : options_(options) {}
  /// One detection at `t_s`: the point (world, m) and its covariance (m^2). Returns true when
  /// it restarted the filter (the first one, or one beyond restart_sigma).
  bool update(const Eigen::Vector3d& point_m, const Eigen::Matrix3d& covariance, double t_s);
  bool started() const { return started_; }
  double last_update_s() const { return time_s_; }
  /// The predicted position at `t_s` (constant velocity from the last update).
  Eigen::Vector3d position_at(double t_s) const;
  Eigen::Vector3d velocity_m_s() const { return state_.tail<3>(); }
  Eigen::Matrix3d velocity_covariance() const { return covariance_.bottomRightCorner<3, 3>(); }
  /// The position's covariance predicted to `t_s`.
  Eigen::Matrix3d position_covariance_at(double t_s) const;
  void reset() { started_ = false; }

 private:
  Eigen::Matrix<double, 6, 6> predicted_covariance(double dt_s) const;
  TargetFilterOptions options_;
  bool started_ = false;
  double time_s_ = 0.0;
  Eigen::Matrix<double, 6, 1> state_ = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 6> covariance_ = Eigen::Matrix<double, 6, 6>::Identity();
};

/// What a detector found in a frame: the target's pixel and, when it knows, its depth (along
/// the optical axis, as a depth camera reports it) or its range (along the pixel's ray: a
/// marker's known size gives it on RGB).
struct Detection {
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();
  std::optional<double> depth_m;
  std::optional<double> range_m;
};

/// Finds the target in a frame, or nothing.
using Detector = std::function<std::optional<Detection>(const CapturedFrame& frame)>;

/// What a controller asks of the board after a frame.
struct TrackCommand {
  bool move = false;     ///< false: nothing is sent
  double pan_us = 0.0;   ///< the pulses (when move)
  double tilt_us = 0.0;
  /// "tracking", "still" (within the dead zone), "coasting" (not seen: aimed at the
  /// prediction), "lost" (held), "waiting" (never seen yet), "restarted" (a jump or re-acquired).
  std::string state;
};

/// The controllers the tracking loop runs: the tracker, and the baseline.
class TrackController {
 public:
  virtual ~TrackController() = default;
  /// One frame: the detection in it (empty: not seen), when it was exposed, and now (board
  /// clock, s). Returns what to send; the loop sends it.
  virtual TrackCommand step(const std::optional<Detection>& seen, double exposed_s, double now_s) = 0;
  /// The pixel it keeps the target on.
  virtual Eigen::Vector2d pixel_px() const = 0;
};

struct TrackerOptions {
  /// The pixel the target is kept on; the principal point if empty.
  std::optional<Eigen::Vector2d> pixel;
  /// From a command leaving the host to the servo starting to move, s (the link and the
  /// servo's own; measure it: docs/tracking.md).
  double command_latency_s = 0.02;
  /// The servos' speed, us/s (hobby servos: 0.1-0.2 s per 60 deg; 4400 us/s is 0.15 s at 0.09 deg/us).
  double slew_us_per_s = 4400.0;
  /// For frames without a time stamp (time_s NaN): exposure to arrival, s.
  double camera_latency_s = 0.05;
  /// How long a frame is exposed, s: a detection in a frame exposed while a servo moved is where
  /// the target was on average over the exposure, so its pose is the mean over it (0: instant).
  double exposure_s = 0.0;
  /// How much the latencies vary, 1 sigma, s: a frame exposed while a servo moves has its pose
  /// known only that well (the pulse's spread over it joins the detection's noise).
  double latency_sigma_s = 0.0;
  /// The detector's noise, 1 sigma per image axis, px.
  double detection_sigma_px = 0.3;
  /// Where each move settles around its pulse, 1 sigma, us (deadband / sqrt(12) and jitter):
  /// the pose's own uncertainty in each detection.
  double settle_sigma_us = 0.5;
  /// A detection with neither depth nor range is this far along its ray, m, with a sigma of
  /// the range itself (a ray's direction is what it knows).
  double default_range_m = 2.0;
  /// A range from a marker's size: its sigma as a fraction of it.
  double range_sigma_fraction = 0.05;
  /// A servo whose wanted angle is within this many pulses of where it stands is not moved
  /// (each move settles afresh within the deadband: smaller moves only redraw it).
  double dead_zone_us = 2.0;
  /// Not seen for this long: coasting on the prediction ends and the pose is held, s.
  double coast_s = 0.5;
  TargetFilterOptions filter;
  AimSolver solver = AimSolver::newton;
};

/// pantilt's tracker (the file's comment). Starts with the servos at (pan_us, tilt_us),
/// settled, at `now_s`.
class Tracker : public TrackController {
 public:
  Tracker(const PanTiltModel& model, const TrackerOptions& options, double pan_us, double tilt_us, double now_s);
  TrackCommand step(const std::optional<Detection>& seen, double exposed_s, double now_s) override;
  Eigen::Vector2d pixel_px() const override { return pixel_; }
  /// The pose the tracker believes the rig had at `t_s` (its command history, slew, backlash).
  JointAngles pose_at(double t_s) const;
  /// The pose a frame stamped `t_s` saw: pose_at, or its mean over the exposure (the options').
  JointAngles exposure_pose(double t_s) const;
  const TargetFilter& filter() const { return filter_; }
  /// The world point a detection in a frame exposed at `t_s` is, and its covariance.
  std::pair<Eigen::Vector3d, Eigen::Matrix3d> world_point(const Detection& seen, double t_s) const;

 private:
  TrackCommand aim_at(double now_s, const std::string& state);
  PanTiltModel model_;
  TrackerOptions options_;
  Eigen::Vector2d pixel_;
  SlewingServo pan_;
  SlewingServo tilt_;
  TargetFilter filter_;
  double frame_period_s_ = 0.0;  ///< between exposures, smoothed; 0 until two frames
  double last_exposed_s_ = std::numeric_limits<double>::quiet_NaN();
};

/// The hobby baseline: per axis, a PID on the pixel error, its output added to the pulse each
/// frame (rpi-deep-pantilt's and pyimagesearch's shape). Gains in us per px (kp), us per px s
/// (ki), us s per px (kd); the signs come from the model (which way a pulse turns the image), as
/// a user finds them by hand. Not seen: holds.
struct PidGains {
  double kp = 0.2;
  double ki = 0.0;
  double kd = 0.0;
};
class PixelPid : public TrackController {
 public:
  PixelPid(const PanTiltModel& model, const PidGains& pan, const PidGains& tilt, std::optional<Eigen::Vector2d> pixel,
           double pan_us, double tilt_us);
  TrackCommand step(const std::optional<Detection>& seen, double exposed_s, double now_s) override;
  Eigen::Vector2d pixel_px() const override { return pixel_; }

 private:
  PanTiltModel model_;
  PidGains gains_[2];
  double sign_[2];  ///< the pulse's sign against the error of each image axis
  Eigen::Vector2d pixel_;
  double pulse_us_[2];
  double integral_[2] = {0.0, 0.0};
  double last_error_[2] = {0.0, 0.0};
  double last_s_ = std::numeric_limits<double>::quiet_NaN();
};

/// One frame of a tracking run.
struct TrackSample {
  double exposed_s = 0.0;  ///< the frame's exposure
  double now_s = 0.0;      ///< when the controller stepped
  std::optional<Detection> seen;
  TrackCommand command;
};

struct TrackLoopOptions {
  double duration_s = 10.0;  ///< on the board's clock
  /// After each frame (a sample): the run's own log, a plot's data.
  std::function<void(const TrackSample&)> on_sample;
  std::function<bool()> cancelled;  ///< asked each frame: true ends the run
};

/// The loop: grab (a camera's grab waits for its next frame: the loop's pace), detect, step the
/// controller, send its command (a move returns at once). Returns the frames' count.
/// Throws device::DeviceError (the board).
int run_tracking(device::ServoLink& link, Camera& camera, const Detector& detect, TrackController& controller,
                 const TrackLoopOptions& options);

/// The latency from a command to the image moving (docs/tracking.md: what TrackerOptions'
/// command_latency_s should be): frames at rest give the image's own frame-to-frame change, then
/// the pan servo is moved by `step_us` and the frames are watched for the first that differs from
/// the last one at rest by more than three times that (and one grey level), where they differ
/// most (the mean over 16 x 16 pixel blocks). Measured from the
/// command to that frame's exposure (CapturedFrame::time_s; its arrival when unstamped, which
/// adds the camera's latency); one frame is its resolution. The servo is moved back after.
struct LatencyMeasurement {
  double command_to_motion_s = 0.0;  ///< to the exposure (or arrival) of the first frame that moved
  double frame_period_s = 0.0;       ///< between the frames at rest: the measurement's resolution
  bool stamped = false;              ///< the frames carried their exposure time
  int frames = 0;                    ///< frames taken after the command
};
/// Throws Error when no frame moves within `timeout_s` (the servo did not move, or the camera
/// does not see it), device::DeviceError (the board).
LatencyMeasurement measure_latency(device::ServoLink& link, Camera& camera, double step_us = 40.0, double timeout_s = 2.0);

}  // namespace pantilt::capture
