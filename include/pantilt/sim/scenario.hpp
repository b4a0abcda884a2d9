/// @file scenario.hpp
/// A synthetic pan-tilt rig with known truth, and what it observes during a calibration sweep.
///
/// The truth: a PanTiltModel (skewed, offset axes) whose servo maps are the servos' *true*
/// behaviour, which differs from the nominal map the user believes in (gain error, and a bend
/// of bow and ripple over the whole travel, a ServoCurve of up to ~2 deg at its ends), plus what
/// a hobby servo does that no affine map captures: each move settles somewhere inside a
/// deadband, offset by backlash against the direction of approach, with pulse jitter; a
/// servo that is not commanded holds where it settled. The world frame is the camera at
/// power-on (both servos at rest, not yet moved), which is the dataset's first frame.
///
/// The sweep: the rest frame, then pan end to end with tilt at rest, then tilt end to end with
/// pan back at rest (so that pan is only nominally at rest: backlash). The sweep ranges are
/// the largest for which the whole board stays in the image.
///
/// Observations (the fast level): each corner's true position in the camera frame, its noisy
/// pixel, and (RGB-D) its noisy 3D position from the pixel and the depth there, with the
/// time-of-flight depth noise sigma_z(z) = 1.5 - 0.5 z + 0.3 z^2 mm (z in m; Fankhauser et al.
/// 2015, Kinect v2).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "pantilt/core/checkerboard.hpp"
#include "pantilt/core/depth_noise.hpp"
#include "pantilt/core/nominal_rig.hpp"
#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::sim {

/// What a hobby servo really does, beyond its true map.
struct ServoBehaviour {
  /// Backlash: a move settles this far short of the commanded pulse, against the direction of
  /// approach (half on each side: +-backlash_us/2).
  double backlash_us = 0.0;
  /// Each move settles uniformly within +-deadband_us/2 of where backlash puts it.
  double deadband_us = 0.0;
  /// Pulse jitter (standard deviation) added to each move.
  double jitter_us = 0.0;
};

/// How a sensor's depth is noisy (its axial sigma_z(z), m, z in m): a time-of-flight camera's
/// curve (Kinect v2, Fankhauser et al. 2015, 1.5 - 0.5 z + 0.3 z^2 mm), a constant 2 mm, 0.6
/// z^2 mm (a structured-light or stereo law, growing with z^2 at twice Kinect's rate), or none
/// along the axis but 1 mm on each coordinate of the 3D corner (isotropic; corners only).
enum class DepthNoise { kinect_v2, constant, quadratic, isotropic };
const char* to_string(DepthNoise law);
DepthNoise depth_noise_from_string(const std::string& name);  ///< throws InputError

/// The sensor's imperfections; each part switches off on its own.
struct SensorModel {
  bool has_depth = true;
  double depth_scale_m = 0.001;  ///< depth image unit (Kinect v2: mm)
  double pixel_sigma_px = 0.1;   ///< corner detection noise
  bool depth_noise = true;       ///< axial sigma_z(z) of the law below
  DepthNoise depth_noise_law = DepthNoise::kinect_v2;
  double lateral_sigma_px = 0.5; ///< lateral depth noise: jitter of where depth is sampled (images)
  int holes_per_frame = 0;       ///< blobs of missing depth (0) per depth image
  double dark_square_dropout = 0.0;  ///< probability that a dark square reads no depth
  bool flying_pixels = true;     ///< mixed depth at depth edges (images)
  bool integer_depth_lookup = false; ///< the paper's integer-pixel colour-to-depth conversion
  double image_noise_sigma = 2.0;    ///< colour image noise, grey levels
  double blur_sigma_px = 1.0;        ///< optical blur of the colour image (lens and demosaicing)
};

/// Axial depth noise of the Kinect v2 (Fankhauser et al. 2015), metres, z in metres.
inline double depth_sigma_m(double z_m) { return kinect_v2_depth_sigma_m(z_m); }

/// The law's axial sigma (0 for isotropic, whose noise is on the 3D corner).
inline double depth_sigma_m(DepthNoise law, double z_m) {
  switch (law) {
    case DepthNoise::kinect_v2: break;
    case DepthNoise::constant: return 2e-3;
    case DepthNoise::quadratic: return 0.6e-3 * z_m * z_m;
    case DepthNoise::isotropic: return 0.0;
  }
  return depth_sigma_m(z_m);
}

/// Isotropic's sigma of each 3D corner coordinate (m).
constexpr double kIsotropicCornerSigma_m = 1e-3;

struct Scenario {
  std::string name;
  std::uint64_t seed = 0;
  /// The truth; its servo maps are the true maps (the true gain).
  PanTiltModel truth;
  ServoBehaviour pan_behaviour;
  ServoBehaviour tilt_behaviour;
  /// What the user believes: the nominal servo maps (rest pulse, datasheet gain, limits).
  ServoMap pan_nominal;
  ServoMap tilt_nominal;
  Checkerboard board;
  /// White margin around the board's outermost squares, in squares (a detector needs a quiet
  /// border; the renderer draws it and the sweep keeps it in view).
  double board_margin_squares = 0.75;
  Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();
  /// A plane behind the board (distance along the optical axis at rest), for depth and colour.
  double background_z_m = 3.0;
  SensorModel sensor;
  int pan_frames = 28;
  int tilt_frames = 10;
  /// Diagonal poses after the cross (core/sweep_plan.hpp), brought toward rest as far as the
  /// whole board needs to stay in view.
  int mixed_frames = 0;
  /// Board placements (station_board): 1, the board above only; each further one the board
  /// turned about the true pan axis beyond the last one's pan range, right then left, so that
  /// neighbouring stations' pan ranges share 10 deg; each further station sweeps pan and tilt
  /// as station 0 does, about its own pan pulse.
  int stations = 1;
  /// Further placements after those: the board turned about the true tilt axis (at rest)
  /// beyond station 0's tilt range, up then down, so that neighbouring stations' tilt ranges
  /// share 10 deg; each swept as station 0 is about its own tilt pulse. Stations are numbered
  /// on from the pan ones.
  int tilt_stations = 0;
  /// Further placements after those, numbered on: the board moved toward or away from the
  /// camera and turned to face it obliquely, each swept as station 0 is, from rest (a later
  /// return to rest: the rest frame, which defines the world, is station 0's). Distances and angles other than station
  /// 0's tell the focal length apart from the board's distance, which a camera calibrated from
  /// the sweep needs (docs/benchmarks.md, the bundle fit).
  std::vector<BoardPlacement> placements;
};

/// The paper's set-up: its Table 1 axes (see presets.hpp), Kinect v2 colour camera, a board of
/// 8 x 11 squares of 100 mm (7 x 10 inner corners) 2 m ahead; servos of nominal 0.09 deg/us
/// around 1500 us whose true gains are 3 % high (pan) and 2 % low (tilt), bending by up to
/// 1.8 deg (pan) and 0.8 deg (tilt) at their ends, 3 us of backlash, 1 us of deadband and
/// 0.3 us of jitter.
Scenario paper_scenario(std::uint64_t seed = 1);

/// A desktop webcam rig: 1280 x 720, fx 900, a board of 10 x 7 squares of 25 mm (9 x 6 inner
/// corners) at 0.7 m, axes skewed by 2-4 deg and offset by 2-5 cm, no depth.
Scenario desk_scenario(std::uint64_t seed = 1);

/// The desk rig with a wide webcam lens: fx 642 on 1280 x 720 (about 90 deg across), strong
/// barrel distortion (k1 -0.27, k2 0.085) with tangential terms (k3 0: the model calibrations
/// fit by default), a board of 9 x 6 inner corners of 30 mm at 0.6 m, no depth, and 8
/// diagonal poses after the cross so that the board visits the image's corners.
Scenario webcam_scenario(std::uint64_t seed = 1);

/// A random plausible rig (random_model), board and servo errors, with depth.
Scenario random_scenario(std::uint64_t seed);

/// A random webcam with a strong lens, as nobody calibrated it: the webcam rig (1280 x 720, 8
/// diagonal poses, RGB only) with fx 560..760, k1 -0.30..-0.18, k2 0.02..0.12 and tangential
/// terms up to 0.0015 (the radial map one-to-one over the image), the axes moved by up to 1.5
/// cm, a board of 6..10 x 4..7 corners at 0.35..1.2 m filling 20..40 % of the image across and
/// turned up to 20 deg about x and 25 about y, 0.05..0.15 px of detector noise.
Scenario random_webcam_scenario(std::uint64_t seed);

/// The scenario with straight true servo maps (each its gain at rest): a rig whose servos do
/// not bend, for the methods that fit lines and for comparing curves against lines.
Scenario with_straight_servos(Scenario scenario);

/// The scenario's true servo maps bent by S-shapes over their travel instead of their preset's
/// bend: terms of degree 3 and 5 of opposite signs (0.8-2 deg and 0.3-0.8 deg at 0.6 of the
/// larger half-travel, signs drawn from the scenario's seed), so each map's slope turns one way
/// near rest and back towards the ends; a sweep over the centre sees the start of it.
/// What aiming beyond the sweep is measured on (docs/aiming.md, "Beyond the sweep").
Scenario with_s_shaped_servos(Scenario scenario);

/// The true servo maps' form a benchmark or pt_eval runs on: each preset's own bend, straight
/// (with_straight_servos) or S-shaped (with_s_shaped_servos).
enum class ServoShape { preset, straight, s_shaped };
const char* to_string(ServoShape shape);
ServoShape servo_shape_from_string(const std::string& name);  ///< preset, straight or s-shaped; throws InputError
Scenario with_servo_shape(Scenario scenario, ServoShape shape);

/// `name` is paper, desk, webcam, random or random-webcam; throws InputError otherwise.
Scenario scenario_by_name(const std::string& name, std::uint64_t seed);

struct CornerObservation {
  int row = 0;
  int col = 0;
  Eigen::Vector3d true_camera_m;  ///< noise-free, camera frame of this frame
  Eigen::Vector2d true_pixel;     ///< noise-free projection
  Eigen::Vector2d pixel;          ///< with detection noise
  /// With depth: back-projected from the noisy pixel and the noisy depth there; without
  /// depth: the true position (an RGB-only rig gets its 3D from PnP, not from here).
  Eigen::Vector3d camera_m;
  bool has_depth = false;
};

struct FrameObservation {
  int frame = 0;
  double pan_us = 0.0;  ///< commanded
  double tilt_us = 0.0;
  JointAngles true_angles;  ///< where the servos really settled
  std::vector<CornerObservation> corners;  ///< row-major: index row * cols + col
  int station = 0;  ///< the board placement it sees (station_board)
  Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();  ///< where that board stood
};

/// Stream numbers of the independent random parts of a scenario (random.hpp's stream): the
/// calibration sweep's servos and corners, and those of later runs on the same rig (the
/// targeting experiment, a simulated live camera), so that each run is repeatable on its own.
enum Stream : std::uint64_t {
  kServoStream = 1,
  kCornerStream = 2,
  kTargetingServoStream = 3,
  kTargetingCornerStream = 4,
  kLiveServoStream = 5,
  kLiveCornerStream = 6,
  kTargetStream = 7,  ///< the targeting experiment's point targets
};

/// A servo as it really moves: the true map (bent), plus backlash, deadband and jitter on each
/// move; a repeated command does not move it, and it powers on at rest (angle zero).
class SimulatedServo {
 public:
  SimulatedServo(const ServoMap& true_map, const ServoBehaviour& behaviour);
  /// Commands `pulse_us`; returns the angle where the servo settles (or holds).
  double move_to(double pulse_us, Rng& rng);
  double angle_rad() const { return angle_rad_; }

 private:
  ServoMap map_;
  ServoBehaviour behaviour_;
  double commanded_us_;
  double angle_rad_ = 0.0;
};

/// The scenario's true rig from power-on: both servos, their randomness from stream `part`.
class SimulatedRig {
 public:
  SimulatedRig(const Scenario& scenario, std::uint64_t part);
  /// Commands both servos (pan first); returns where they settled.
  JointAngles move_to(double pan_us, double tilt_us);

 private:
  SimulatedServo pan_;
  SimulatedServo tilt_;
  Rng rng_;
};

/// What the camera observes of the board with the rig at `true_angles` (commanded at the
/// pulses given), its noise from stream `part` and the frame index. Deterministic.
FrameObservation observe_frame(const Scenario& scenario, int frame, double pan_us, double tilt_us,
                               const JointAngles& true_angles, std::uint64_t part);

/// What the camera measures of a point target (world frame) with the rig at `true_angles`, as
/// it measures a corner: its pixel with the detector's noise, and (RGB-D) its 3D position
/// from that pixel and the noisy depth there; without depth its true 3D position (an RGB-only
/// rig has no measurement of a lone point's depth). Noise from stream `part` and `index`.
CornerObservation observe_point(const Scenario& scenario, const Eigen::Vector3d& world_m, const JointAngles& true_angles,
                                std::uint64_t part, std::uint64_t index);

/// One pose of the sweep: the commanded pulses and the board station it looks at.
struct SweepPose {
  double pan_us = 0.0;
  double tilt_us = 0.0;
  int station = 0;
};

/// The sweep (rest, pan end to end, tilt end to end), ranges chosen so that the whole board,
/// its white margin included, stays in the image with 1 % to spare; then each further
/// station's (its pan pulse, its pan sweep, its tilt sweep there); then each placement's,
/// planned as station 0's for that board. Throws InputError when a
/// placement's board is not wholly in view at rest.
std::vector<SweepPose> sweep_poses(const Scenario& scenario);
/// sweep_poses' commanded pulses alone.
std::vector<std::pair<double, double>> sweep_pulses(const Scenario& scenario);

/// How a station's board is turned from station 0's: about the true pan axis, or (a tilt
/// station) about the true tilt axis at rest; zero for station 0 and the placements.
struct StationTurn {
  double pan_rad = 0.0;
  double tilt_rad = 0.0;
};
/// The number of stations: `stations` (at least 1), `tilt_stations` and `placements`.
int station_count(const Scenario& scenario);
/// Each station's turn (station 0 and the placements: none), one entry per station.
std::vector<StationTurn> station_turns(const Scenario& scenario);
/// Where the board stands at `station` (0: world_T_board).
Eigen::Isometry3d station_board(const Scenario& scenario, int station);
/// The scenario with its board at `station`.
Scenario at_station(const Scenario& scenario, int station);
/// The distance factor a live session asks the nearer placement at (distance_placement_factor
/// of the board's corners as the true camera sees them at rest, noise-free).
double nearer_placement_factor(const Scenario& scenario);

/// Runs the sweep on the true rig: settles the servos (behaviour drawn from the seed) and
/// observes the board. Deterministic for the scenario's seed.
std::vector<FrameObservation> observe_sweep(const Scenario& scenario);

/// What the rig's user believes of it: the true camera (the synthetic rig's intrinsics are
/// known), the board and the nominal servo maps.
NominalRig nominal_rig(const Scenario& scenario);

/// The calibration a perfect calibrator would return: the true axes, the true servo maps (gain
/// and backlash) with the nominal limits, the camera.
PanTiltModel true_calibration(const Scenario& scenario);

}  // namespace pantilt::sim
