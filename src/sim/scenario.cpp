// The synthetic rig's presets, its sweep and its corner observations (see scenario.hpp).
#include "pantilt/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::sim {
namespace {


/// A board `distance_m` ahead on the optical axis, centred, turned by small angles (deg) about
/// the camera's x and y so that it is not exactly fronto-parallel.
Eigen::Isometry3d board_ahead(const Checkerboard& board, double distance_m, double about_x_deg, double about_y_deg) {
  Eigen::Isometry3d world_T_board = Eigen::Isometry3d::Identity();
  world_T_board.linear() = (Eigen::AngleAxisd(deg_to_rad(about_y_deg), Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(deg_to_rad(about_x_deg), Eigen::Vector3d::UnitX()))
                               .toRotationMatrix();
  const Eigen::Vector3d centre_in_board((board.cols - 1) * board.square_m / 2, (board.rows - 1) * board.square_m / 2, 0);
  world_T_board.translation() = Eigen::Vector3d(0, 0, distance_m) - world_T_board.linear() * centre_in_board;
  return world_T_board;
}

ServoMap with_gain(const ServoMap& map, double gain_rad_per_us) {
  return ServoMap(map.rest_us(), gain_rad_per_us, map.min_us(), map.max_us());
}

/// The map bent over its whole travel by a curve of the given terms (deg, degree 2, 3, ...,
/// on the larger half of the travel: each term's size at that end): a hobby servo's
/// potentiometer and gears.
ServoMap bent(const ServoMap& map, std::vector<double> terms_deg) {
  ServoCurve curve;
  curve.scale_us = std::max(map.rest_us() - map.min_us(), map.max_us() - map.rest_us());
  for (const double term : terms_deg) curve.coefficients_rad.push_back(deg_to_rad(term));
  return map.with_calibrated_range(map.min_us(), map.max_us()).with_curve(curve);
}

/// Whether the whole board, its white margin included, is in the image with a `margin`
/// (fraction of the image size) to spare: a detector needs the outer squares' edges.
bool board_visible(const Scenario& s, double pan_rad, double tilt_rad, double margin) {
  const PinholeCamera& camera = s.truth.camera;
  const double sq = s.board.square_m;
  const double m = s.board_margin_squares * sq;
  const Eigen::Vector2d low(-sq - m, -sq - m);
  const Eigen::Vector2d high(s.board.cols * sq + m, s.board.rows * sq + m);
  constexpr int kSamples = 8;  // along each side of the outline (distortion bends it)
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i <= kSamples; ++i) {
      const double f = double(i) / kSamples;
      const Eigen::Vector2d q = side == 0 ? Eigen::Vector2d(low.x() + f * (high.x() - low.x()), low.y())
                                : side == 1 ? Eigen::Vector2d(low.x() + f * (high.x() - low.x()), high.y())
                                : side == 2 ? Eigen::Vector2d(low.x(), low.y() + f * (high.y() - low.y()))
                                            : Eigen::Vector2d(high.x(), low.y() + f * (high.y() - low.y()));
      const Eigen::Vector3d p =
          s.truth.camera_from_world(s.world_T_board * Eigen::Vector3d(q.x(), q.y(), 0.0), pan_rad, tilt_rad);
      if (p.z() <= 0.0) return false;
      const Eigen::Vector2d pixel = camera.project(p);
      if (pixel.x() < margin * camera.width || pixel.x() > (1 - margin) * camera.width ||
          pixel.y() < margin * camera.height || pixel.y() > (1 - margin) * camera.height) {
        return false;
      }
    }
  }
  return true;
}

/// The furthest pulse from rest, in steps of 1 us toward `limit_us`, at which every corner is
/// still in view with its margin (the other joint at rest), rounded to the firmware's step.
double furthest_visible_pulse(const Scenario& s, bool pan, double limit_us) {
  const ServoMap& servo = pan ? s.truth.pan_servo : s.truth.tilt_servo;
  const double step = limit_us > servo.rest_us() ? 1.0 : -1.0;
  double pulse = servo.rest_us();
  while ((limit_us - (pulse + step)) * step >= 0.0) {
    const double angle = servo.angle_rad(pulse + step);
    if (!board_visible(s, pan ? angle : 0.0, pan ? 0.0 : angle, 0.01)) break;
    pulse += step;
  }
  return quantise_pulse_us(pulse);
}

}  // namespace

Scenario paper_scenario(std::uint64_t seed) {
  Scenario s;
  s.name = "paper";
  s.seed = seed;
  s.truth = paper_model();
  s.pan_nominal = s.truth.pan_servo;
  s.tilt_nominal = s.truth.tilt_servo;
  s.truth.pan_servo = with_gain(s.pan_nominal, s.pan_nominal.gain_rad_per_us() * 1.03);
  s.truth.tilt_servo = with_gain(s.tilt_nominal, s.tilt_nominal.gain_rad_per_us() * 0.98);
  // Bow and ripple: 1.8 deg (pan) and 0.8 deg (tilt) at the travel's ends.
  s.truth.pan_servo = bent(s.truth.pan_servo, {0.9, -0.6, 0.0, 0.3});
  s.truth.tilt_servo = bent(s.truth.tilt_servo, {-0.5, 0.3});
  s.pan_behaviour = {3.0, 1.0, 0.3};
  s.tilt_behaviour = {3.0, 1.0, 0.3};
  s.board = Checkerboard{10, 7, 0.1};
  s.board_margin_squares = 0.75;
  s.world_T_board = board_ahead(s.board, 2.0, 3.0, -4.0);
  s.background_z_m = 3.2;
  s.sensor.holes_per_frame = 3;
  s.pan_frames = 28;
  s.tilt_frames = 10;
  return s;
}

Scenario desk_scenario(std::uint64_t seed) {
  Scenario s;
  s.name = "desk";
  s.seed = seed;
  PinholeCamera camera;
  camera.width = 1280;
  camera.height = 720;
  camera.fx = 905.0;
  camera.fy = 903.0;
  camera.cx = 641.3;
  camera.cy = 358.2;
  camera.distortion = {-0.08, 0.05, 0.0005, -0.0003, 0.0};
  const ServoMap pan_nominal = hobby_servo(90.0);
  const ServoMap tilt_nominal = hobby_servo(45.0);
  s.pan_nominal = pan_nominal;
  s.tilt_nominal = tilt_nominal;
  // Pan about camera -y skewed by ~3 deg, 3-4 cm behind and beside the lens; tilt about +x
  // skewed by ~2 deg, 4 cm above and 2.5 cm behind it.
  const Eigen::Vector3d pan_direction = (Eigen::AngleAxisd(deg_to_rad(3.0), Eigen::Vector3d(1, 0, 0.4).normalized()) *
                                         Eigen::Vector3d(0, -1, 0));
  const Eigen::Vector3d tilt_direction = (Eigen::AngleAxisd(deg_to_rad(2.2), Eigen::Vector3d(0, 0.5, 1).normalized()) *
                                          Eigen::Vector3d(1, 0, 0));
  s.truth = PanTiltModel{RotationAxis(pan_direction, Eigen::Vector3d(0.021, 0.0, -0.034)),
                          RotationAxis(tilt_direction, Eigen::Vector3d(0.0, -0.041, -0.025)),
                          with_gain(pan_nominal, pan_nominal.gain_rad_per_us() * 1.04),
                          with_gain(tilt_nominal, tilt_nominal.gain_rad_per_us() * 0.97), camera};
  // A cheaper servo: more bow, 2 deg at pan's ends.
  s.truth.pan_servo = bent(s.truth.pan_servo, {-1.2, 0.5, 0.3});
  s.truth.tilt_servo = bent(s.truth.tilt_servo, {0.6, -0.4});
  s.pan_behaviour = {4.0, 2.0, 0.5};
  s.tilt_behaviour = {4.0, 2.0, 0.5};
  s.board = Checkerboard{9, 6, 0.025};
  s.board_margin_squares = 0.75;
  s.world_T_board = board_ahead(s.board, 0.7, -2.0, 3.0);
  s.background_z_m = 1.3;
  s.sensor.has_depth = false;
  s.sensor.pixel_sigma_px = 0.05;
  s.sensor.holes_per_frame = 0;
  s.pan_frames = 21;
  s.tilt_frames = 10;
  return s;
}

Scenario webcam_scenario(std::uint64_t seed) {
  Scenario s = desk_scenario(seed);
  s.name = "webcam";
  // A wide webcam lens (about 90 deg across): strong barrel distortion and a little
  // decentring, as OpenCV's calibration finds on such lenses.
  PinholeCamera& camera = s.truth.camera;
  camera.fx = 642.0;
  camera.fy = 640.5;
  camera.cx = 646.2;
  camera.cy = 361.7;
  camera.distortion = {-0.27, 0.085, 0.0009, -0.0006, 0.0};
  s.board = Checkerboard{9, 6, 0.03};
  s.world_T_board = board_ahead(s.board, 0.6, -2.0, 3.0);
  s.mixed_frames = 8;  // the distortion needs corners near the image's corners
  return s;
}

Scenario random_scenario(std::uint64_t seed) {
  Scenario s;
  s.name = "random";
  s.seed = seed;
  s.truth = random_model(seed);
  Rng rng = stream(seed, 99);
  s.pan_nominal = s.truth.pan_servo;
  s.tilt_nominal = s.truth.tilt_servo;
  s.truth.pan_servo = with_gain(s.pan_nominal, s.pan_nominal.gain_rad_per_us() * (1 + uniform(rng, -0.05, 0.05)));
  s.truth.tilt_servo = with_gain(s.tilt_nominal, s.tilt_nominal.gain_rad_per_us() * (1 + uniform(rng, -0.05, 0.05)));
  // Bow and ripple of up to ~2 deg at the travel's ends.
  for (ServoMap* servo : {&s.truth.pan_servo, &s.truth.tilt_servo}) {
    *servo = bent(*servo, {uniform(rng, -1.0, 1.0), uniform(rng, -0.6, 0.6), uniform(rng, -0.3, 0.3)});
  }
  s.pan_behaviour = {uniform(rng, 0, 5), uniform(rng, 0, 2), uniform(rng, 0, 0.5)};
  s.tilt_behaviour = {uniform(rng, 0, 5), uniform(rng, 0, 2), uniform(rng, 0, 0.5)};
  const int cols = int(uniform(rng, 5, 12));
  const int rows = int(uniform(rng, 4, std::min(cols, 9)));
  const double distance = uniform(rng, 0.6, 3.0);
  // The board (with its margin) spans 20..35 % of the image width and at most 45 % of its
  // height at that distance, so that both sweeps can turn it well across the view.
  const double margin = 0.75;
  const double across = uniform(rng, 0.2, 0.35) * s.truth.camera.width / s.truth.camera.fx * distance / (cols + 1 + 2 * margin);
  const double down = 0.45 * s.truth.camera.height / s.truth.camera.fy * distance / (rows + 1 + 2 * margin);
  s.board = Checkerboard{cols, rows, std::min(across, down)};
  s.board_margin_squares = margin;
  s.world_T_board = board_ahead(s.board, distance, uniform(rng, -5, 5), uniform(rng, -5, 5));
  s.background_z_m = distance * uniform(rng, 1.3, 2.0);
  s.sensor.holes_per_frame = 2;
  s.pan_frames = int(uniform(rng, 12, 30));
  s.tilt_frames = int(uniform(rng, 8, 14));
  return s;
}

Scenario with_straight_servos(Scenario s) {
  for (ServoMap* map : {&s.truth.pan_servo, &s.truth.tilt_servo}) {
    *map = ServoMap(map->rest_us(), map->gain_rad_per_us(), map->min_us(), map->max_us(), map->backlash_us());
  }
  return s;
}

const char* to_string(DepthNoise law) {
  switch (law) {
    case DepthNoise::kinect_v2: return "kinect";
    case DepthNoise::constant: return "constant";
    case DepthNoise::quadratic: return "quadratic";
    case DepthNoise::isotropic: return "isotropic";
  }
  return "?";
}

DepthNoise depth_noise_from_string(const std::string& name) {
  for (const DepthNoise law : {DepthNoise::kinect_v2, DepthNoise::constant, DepthNoise::quadratic, DepthNoise::isotropic}) {
    if (name == to_string(law)) return law;
  }
  throw InputError("--depth-noise must be kinect, constant, quadratic or isotropic, not '" + name + "'");
}

Scenario scenario_by_name(const std::string& name, std::uint64_t seed) {
  if (name == "paper") return paper_scenario(seed);
  if (name == "desk") return desk_scenario(seed);
  if (name == "webcam") return webcam_scenario(seed);
  if (name == "random") return random_scenario(seed);
  throw InputError("unknown preset '" + name + "': use paper, desk, webcam or random");
}

namespace {

/// Station 0's sweep ranges.
std::pair<SweepRange, SweepRange> station_zero_ranges(const Scenario& s) {
  return {SweepRange{furthest_visible_pulse(s, true, s.truth.pan_servo.min_us()),
                     furthest_visible_pulse(s, true, s.truth.pan_servo.max_us()), s.pan_frames},
          SweepRange{furthest_visible_pulse(s, false, s.truth.tilt_servo.min_us()),
                     furthest_visible_pulse(s, false, s.truth.tilt_servo.max_us()), s.tilt_frames}};
}

/// How `station`'s board is turned from station 0's, given station 0's ranges: the first
/// `stations` about pan, right then left; the `tilt_stations` after them about tilt, up (a
/// larger tilt pulse) then down. Neighbours share 10 deg of their joint's travel.
StationTurn station_turn(const Scenario& s, const SweepRange& pan_range, const SweepRange& tilt_range, int station) {
  if (station <= 0) return {};
  const bool about_pan = station < s.stations;
  const int k = about_pan ? station : station - s.stations + 1;
  const ServoMap& servo = about_pan ? s.truth.pan_servo : s.truth.tilt_servo;
  const SweepRange& range = about_pan ? pan_range : tilt_range;
  const double step =
      std::max(deg_to_rad(5.0), servo.angle_rad(range.high_us) - servo.angle_rad(range.low_us) - deg_to_rad(10.0));
  const double angle = (k % 2 == 1 ? 1.0 : -1.0) * double((k + 1) / 2) * step;
  return about_pan ? StationTurn{angle, 0.0} : StationTurn{0.0, angle};
}

/// The board turned about the true pan axis, then about the true tilt axis at rest.
Eigen::Isometry3d board_turned(const Scenario& s, const StationTurn& by) {
  Eigen::Isometry3d board = s.world_T_board;
  for (const auto& [axis, angle] : {std::pair{&s.truth.tilt_axis, by.tilt_rad}, std::pair{&s.truth.pan_axis, by.pan_rad}}) {
    board = axis->isometry(angle) * board;
  }
  return board;
}

std::vector<std::pair<double, double>> station_zero_plan(const Scenario& s, const SweepRange& pan,
                                                         const SweepRange& tilt) {
  const double pan_rest = s.truth.pan_servo.rest_us();
  const double tilt_rest = s.truth.tilt_servo.rest_us();
  const std::size_t cross = std::size_t(1 + s.pan_frames + s.tilt_frames);
  // The ranges end where the board touches the image's edge with the other joint at rest;
  // at a diagonal pose perspective can push a corner of the board out, so the diagonal poses
  // come in toward rest until all of them see the whole board.
  for (MixedPoses mixed{s.mixed_frames, 1.0};; mixed.fraction *= 0.95) {
    std::vector<std::pair<double, double>> pulses = sweep_plan(pan_rest, tilt_rest, pan, tilt, mixed);
    const bool all_visible = std::all_of(pulses.begin() + std::ptrdiff_t(cross), pulses.end(), [&](const auto& p) {
      return board_visible(s, s.truth.pan_servo.angle_rad(p.first), s.truth.tilt_servo.angle_rad(p.second), 0.01);
    });
    if (all_visible || mixed.fraction < 0.2) return pulses;
  }
}

/// The pan and tilt stations with station 0 (the placements come after them).
int turned_station_count(const Scenario& s) { return std::max(1, s.stations) + std::max(0, s.tilt_stations); }

/// The board of placement `index` (Scenario::placements).
Eigen::Isometry3d board_placed(const Scenario& s, std::size_t index) {
  const BoardPlacement& placement = s.placements.at(index);
  const Checkerboard& b = s.board;
  const Eigen::Vector3d centre = s.world_T_board * (0.5 * (b.corner_m(0, 0) + b.corner_m(b.rows - 1, b.cols - 1)));
  // Turned about its own vertical through its centre, then moved along the line to its centre.
  Eigen::Isometry3d turn = RotationAxis(s.world_T_board.linear().col(1), centre).isometry(deg_to_rad(placement.turn_deg));
  turn.pretranslate((placement.distance_factor - 1.0) * centre);
  return turn * s.world_T_board;
}

/// Station `station`'s board: station 0's, turned (pan and tilt stations) or placed.
Eigen::Isometry3d board_of_station(const Scenario& s, const SweepRange& pan_range, const SweepRange& tilt_range,
                                   int station) {
  if (station >= turned_station_count(s)) return board_placed(s, std::size_t(station - turned_station_count(s)));
  return board_turned(s, station_turn(s, pan_range, tilt_range, station));
}

}  // namespace

int station_count(const Scenario& s) { return turned_station_count(s) + int(s.placements.size()); }

std::vector<StationTurn> station_turns(const Scenario& s) {
  std::vector<StationTurn> turns{StationTurn{}};
  if (station_count(s) <= 1) return turns;
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  for (int station = 1; station < turned_station_count(s); ++station) turns.push_back(station_turn(s, pan_range, tilt_range, station));
  turns.resize(std::size_t(station_count(s)));
  return turns;
}

Eigen::Isometry3d station_board(const Scenario& s, int station) {
  if (station <= 0) return s.world_T_board;
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  return board_of_station(s, pan_range, tilt_range, station);
}

Scenario at_station(const Scenario& s, int station) {
  Scenario moved = s;
  moved.world_T_board = station_board(s, station);
  return moved;
}

std::vector<SweepPose> sweep_poses(const Scenario& s) {
  // Station 0's plan and each further station's: the board turned by a joint's angle sees the
  // same as station 0's board with that joint that much less, so its ranges are station 0's
  // moved by it.
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  std::vector<SweepPose> poses;
  for (const auto& [pan_us, tilt_us] : station_zero_plan(s, pan_range, tilt_range)) poses.push_back({pan_us, tilt_us, 0});
  for (int station = 1; station < turned_station_count(s); ++station) {
    const StationTurn turn = station_turn(s, pan_range, tilt_range, station);
    // The pulses that turn the camera onto this station's board, and its ranges about them,
    // within the servos' limits.
    const auto moved = [](const ServoMap& servo, const SweepRange& range, double angle_rad) {
      // The pulse at the angle `angle_rad` beyond `pulse_us` on the true map, within the limits.
      const auto turned = [&](double pulse_us) {
        return quantise_pulse_us(std::clamp(servo.pulse_us(servo.angle_rad(pulse_us) + angle_rad), servo.min_us(), servo.max_us()));
      };
      return std::pair{turned(servo.rest_us()), SweepRange{turned(range.low_us), turned(range.high_us), range.frames}};
    };
    const auto [pan_centre, pan_moved] = moved(s.truth.pan_servo, pan_range, turn.pan_rad);
    const auto [tilt_centre, tilt_moved] = moved(s.truth.tilt_servo, tilt_range, turn.tilt_rad);
    for (const auto& [pan_us, tilt_us] : sweep_plan(pan_centre, tilt_centre, pan_moved, tilt_moved)) {
      poses.push_back({pan_us, tilt_us, station});
    }
  }
  // Each placement: planned as station 0's for that board (its rest pose a later return to
  // rest: the rest frame, the world's, is station 0's).
  for (std::size_t k = 0; k < s.placements.size(); ++k) {
    const int station = turned_station_count(s) + int(k);
    Scenario placed = s;
    placed.world_T_board = board_placed(s, k);
    if (!board_visible(placed, 0.0, 0.0, 0.01)) {
      std::ostringstream problem;
      problem << "board placement " << k + 1 << " (" << s.placements[k].distance_factor << " of the distance, turned "
              << s.placements[k].turn_deg << " deg): the board is not wholly in view at rest";
      throw InputError(problem.str());
    }
    const auto [placed_pan, placed_tilt] = station_zero_ranges(placed);
    const std::vector<std::pair<double, double>> plan = station_zero_plan(placed, placed_pan, placed_tilt);
    for (const auto& [pan_us, tilt_us] : plan) poses.push_back({pan_us, tilt_us, station});
  }
  return poses;
}

std::vector<std::pair<double, double>> sweep_pulses(const Scenario& s) {
  std::vector<std::pair<double, double>> pulses;
  for (const SweepPose& pose : sweep_poses(s)) pulses.push_back({pose.pan_us, pose.tilt_us});
  return pulses;
}

SimulatedServo::SimulatedServo(const ServoMap& true_map, const ServoBehaviour& behaviour)
    : map_(true_map), behaviour_(behaviour), commanded_us_(true_map.rest_us()) {}

double SimulatedServo::move_to(double pulse_us, Rng& rng) {
  if (pulse_us != commanded_us_) {
    const double direction = pulse_us > commanded_us_ ? 1.0 : -1.0;
    commanded_us_ = pulse_us;
    const double settled_us = pulse_us - direction * behaviour_.backlash_us / 2 +
                              uniform(rng, -behaviour_.deadband_us / 2, behaviour_.deadband_us / 2) +
                              normal(rng, behaviour_.jitter_us);
    angle_rad_ = map_.angle_rad(settled_us);
  }
  return angle_rad_;
}

SimulatedRig::SimulatedRig(const Scenario& scenario, std::uint64_t part)
    : pan_(scenario.truth.pan_servo, scenario.pan_behaviour),
      tilt_(scenario.truth.tilt_servo, scenario.tilt_behaviour),
      rng_(stream(scenario.seed, part)) {}

JointAngles SimulatedRig::move_to(double pan_us, double tilt_us) {
  // The tilt servo rides on the pan arm; both are commanded together, pan first.
  JointAngles angles;
  angles.pan_rad = pan_.move_to(pan_us, rng_);
  angles.tilt_rad = tilt_.move_to(tilt_us, rng_);
  return angles;
}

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
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  for (int station = 0; station < station_count(s); ++station) {
    at.push_back(s);
    at.back().world_T_board = board_of_station(s, pan_range, tilt_range, station);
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
