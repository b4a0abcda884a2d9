/// @file sim_tracking.hpp
/// The synthetic rig for tracking, on a simulated clock: a board whose servos slew at a hobby
/// servo's speed and settle as the scenario's true servos do (backlash, deadband, jitter: a fresh
/// draw each move), a target moving on a trajectory in the world, and a camera that renders it
/// (a red disc or an ArUco marker of known size on grey) at a frame rate, delivering each frame a latency after its
/// exposure. The camera's grab waits on the board's clock, so a tracking loop over them runs
/// faster than real time; the truth (the target's pixel at each exposure) is kept for tests and
/// benchmarks.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/capture/camera.hpp"
#include "pantilt/capture/tracking.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::capture {

/// Where the synthetic rig's true servos are over time, and the clock a simulated camera's
/// frames wait on: the simulated board (SimSlewingBoard), or pt_fwsim's measured widths in real
/// time (widths_pose_source).
class TruePoseSource {
 public:
  virtual ~TruePoseSource() = default;
  virtual double now_s() = 0;
  virtual void wait_s(double seconds) = 0;
  /// The true joint angles at `t_s` (at most now).
  virtual JointAngles true_angles_at(double t_s) = 0;
};

/// The simulated board: ServoLink's calls on the scenario's true servos, slewing.
class SimSlewingBoard : public device::ServoLink, public TruePoseSource {
 public:
  /// slew_us_per_s: the servos' speed; command_latency_s: a command to the servo starting.
  /// The servos start at power-on: rest, angle zero. `part`: the settling draws' random stream.
  SimSlewingBoard(const sim::Scenario& scenario, double slew_us_per_s, double command_latency_s, std::uint64_t part = 71);
  void move(double pan_us, double tilt_us) override;
  device::ServoStatus status() override;
  device::ServoLimits limits() override { return limits_; }
  device::ServoStatus wait_until_settled(double timeout_s) override;
  std::string firmware() const override { return "simulated slewing board"; }
  double now_s() override { return clock_s_; }
  void wait_s(double seconds) override;
  /// The true joint angles at `t_s` (the past included).
  JointAngles true_angles_at(double t_s) override;
  /// Commands that moved a servo.
  int moves() const { return moves_; }

 private:
  struct Settle {
    double start_s;
    double offset_us;  ///< where this move settles from its pulse (backlash, deadband, jitter)
  };
  double true_angle(const ServoMap& map, const sim::ServoBehaviour& behaviour, const SlewingServo& servo,
                    const std::vector<Settle>& settles, double t_s) const;
  void command(const sim::ServoBehaviour& behaviour, SlewingServo& servo, std::vector<Settle>& settles, double pulse_us);
  sim::Scenario scenario_;
  SlewingServo pan_;
  SlewingServo tilt_;
  std::vector<Settle> pan_settles_;
  std::vector<Settle> tilt_settles_;
  device::ServoLimits limits_{600, 2400, 600, 2400};
  sim::Rng rng_;
  double clock_s_ = 0.0;
  int moves_ = 0;
};

/// Where the target is over time, as seen from the rig: its azimuth (right of the optical axis at
/// rest) and elevation (above it) in degrees and its range, in the world frame.
struct TargetMotion {
  enum class Kind {
    still,       ///< at (azimuth, elevation)
    step,        ///< there until at_s, then step_deg further in azimuth
    constant,    ///< from at_s on, rate_deg_s along `heading_deg` (0: in azimuth, 90: in elevation)
    sinusoid,    ///< amplitude_deg sin(2 pi t / period_s) in azimuth about the start
    random_walk, ///< a smooth random path (a sum of sinusoids from `seed`) of about amplitude_deg
    stops,       ///< constant until stop_s, then still
  };
  Kind kind = Kind::still;
  double range_m = 2.0;
  double azimuth_deg = 0.0;
  double elevation_deg = 0.0;
  double at_s = 0.0;
  double step_deg = 20.0;
  double rate_deg_s = 10.0;
  double heading_deg = 0.0;
  double amplitude_deg = 10.0;
  double period_s = 4.0;
  double stop_s = 5.0;
  std::uint64_t seed = 1;
  /// The direction at `t_s` (deg), and the point (world, m).
  Eigen::Vector2d angles_deg_at(double t_s) const;
  Eigen::Vector3d position_at(double t_s) const;
};

/// Parses "still", "step", "constant:10", "sinusoid", "random", "stops" with optional
/// ":RATE_OR_AMPLITUDE" (deg/s for constant and stops, deg for step, sinusoid and random).
/// Throws InputError naming the choices.
TargetMotion target_motion(const std::string& spec);

struct SimTargetOptions {
  double fps = 30.0;
  /// From the exposure (its middle: the frame's stamp) to the frame reaching the host, s.
  double latency_s = 0.05;
  /// How long each frame is exposed, s: a moving target (or camera) blurs over it; 0: instant.
  double exposure_s = 0.0;
  /// The disc's diameter, or the marker's side, m (its image size gives its range).
  double diameter_m = 0.10;
  /// -1: a red disc; 0 or more: that ArUco marker of the 4X4_50 dictionary (a white margin of
  /// one module around it), facing the camera (needs OpenCV's aruco module).
  int marker_id = -1;
  /// The detector's noise: the disc is drawn this far off (1 sigma per axis), px.
  double detection_sigma_px = 0.2;
  std::uint64_t part = 72;
};

/// One frame's truth: when it was exposed, where the target really was in it (px; empty: out of
/// the image or behind), and the true pose then.
struct TargetTruth {
  double exposed_s = 0.0;
  std::optional<Eigen::Vector2d> pixel_px;
  JointAngles pose;  ///< the true pose at the exposure
};

/// The camera: each grab waits on the pose source's clock until the next frame arrives (exposed
/// at multiples of 1/fps from the camera's start, `latency_s` before it arrives), and renders the
/// target at the true pose of its exposure; the target's motion runs from the camera's start.
/// Frames are stamped with their exposure time (time_s).
class SimTargetCamera : public Camera {
 public:
  SimTargetCamera(const sim::Scenario& scenario, TruePoseSource& poses, const TargetMotion& motion,
                  const SimTargetOptions& options = {});
  CapturedFrame grab() override;
  bool has_depth() const override { return false; }
  std::string description() const override;
  /// When the camera started (the motion's time zero, the first frame's exposure).
  double start_s() const { return start_s_; }
  /// Every grabbed frame's truth, in order.
  const std::vector<TargetTruth>& truth() const { return truth_; }
  const TargetMotion& motion() const { return motion_; }
  /// The detector for its frames (targets.hpp's blob_detector or aruco_detector): the target's
  /// centre, its range from its size with the user's calibrated camera.
  Detector detector(const PinholeCamera& camera) const;

 private:
  void draw_target(cv::Mat& image, double t_s, const JointAngles& pose, const Eigen::Vector2d& noise_px) const;
  void draw_marker(cv::Mat& image, const Eigen::Vector3d& centre_world, const JointAngles& pose, const Eigen::Vector2d& noise_px) const;
  sim::Scenario scenario_;
  TruePoseSource& poses_;
  double start_s_;
  TargetMotion motion_;
  SimTargetOptions options_;
  sim::Rng rng_;
  long frame_ = -1;
  std::vector<TargetTruth> truth_;
};

/// The true servos of `scenario` (from power-on: backlash, deadband, jitter) at the widths
/// pt_fwsim measures on the firmware's pins (its widths file), on the host's steady clock (the
/// serial link's): a SimTargetCamera on it runs in real time beside pt_track --device.
std::unique_ptr<TruePoseSource> widths_pose_source(const sim::Scenario& scenario, const std::string& widths_file);

/// The angle (rad) between the ray through `pixel` at the true pose and the target: how far the
/// rig points from it.
double pointing_error_rad(const PanTiltModel& truth, const JointAngles& pose, const Eigen::Vector2d& pixel,
                          const Eigen::Vector3d& target_world_m);

struct SimTrackingOptions {
  double slew_us_per_s = 4400.0;     ///< the true servos' speed (0.15 s per 60 deg at 0.09 deg/us)
  double command_latency_s = 0.02;   ///< the true command latency
  SimTargetOptions camera;
  double duration_s = 5.0;
};

/// A tracking run on the synthetic rig, and its figures against the truth.
struct SimTrackingRun {
  std::vector<TargetTruth> truth;   ///< each frame's
  std::vector<TrackSample> samples;
  int moves = 0;                    ///< commands that moved a servo
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  ///< where the target should be
  TargetMotion motion;
  double start_s = 0.0;  ///< the motion's time zero on the board's clock
  PanTiltModel true_model;
  /// Over the frames exposed in [from_s, to_s): the RMS of where the target really was from the
  /// pixel (px; a frame without it in view counts as the image's half-diagonal), the RMS pointing
  /// error (deg), the mean of the error's u component (px: a steady lag shows), commands a second.
  double rms_px(double from_s, double to_s) const;
  double rms_deg(double from_s, double to_s) const;
  double mean_u_px(double from_s, double to_s) const;
  double commands_per_s(double from_s, double to_s) const;
  /// A step at motion.at_s: the largest pointing error beyond the target, in the step's direction
  /// (deg), and the first frame after which the pointing error stays within 2 % of the step
  /// (s after it; NaN: never).
  double overshoot_deg() const;
  double settling_s() const;
};

/// Runs `controller` (built for the scenario's rest pulses at time 0) on the synthetic rig:
/// SimSlewingBoard, SimTargetCamera and its blob detector with `camera` (the calibration's).
SimTrackingRun run_sim_tracking(const sim::Scenario& scenario, const TargetMotion& motion, TrackController& controller,
                                const PinholeCamera& camera, const SimTrackingOptions& options = {});

}  // namespace pantilt::capture
