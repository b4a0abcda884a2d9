// The synthetic rig's presets (scenario.hpp): the paper's set-up, a desk webcam, a wide lens,
// random rigs, and the depth noise laws' names.
#include <algorithm>
#include <cmath>

#include "pantilt/core/detail/nearest_name.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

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
/// on `reach` of the larger half of the travel: each term's size there): a hobby servo's
/// potentiometer and gears.
ServoMap bent(const ServoMap& map, std::vector<double> terms_deg, double reach = 1.0) {
  ServoCurve curve;
  curve.scale_us = reach * std::max(map.rest_us() - map.min_us(), map.max_us() - map.rest_us());
  for (const double term : terms_deg) curve.coefficients_rad.push_back(deg_to_rad(term));
  return map.with_calibrated_range(map.min_us(), map.max_us()).with_curve(curve);
}

/// The map without its bend: the line of its gain at rest, its limits and backlash kept.
ServoMap straight(const ServoMap& map) {
  return ServoMap(map.rest_us(), map.gain_rad_per_us(), map.min_us(), map.max_us(), map.backlash_us());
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

Scenario random_webcam_scenario(std::uint64_t seed) {
  Scenario s = webcam_scenario(seed);
  s.name = "random-webcam";
  Rng rng = stream(seed, 97);
  PinholeCamera& camera = s.truth.camera;
  camera.fx = uniform(rng, 560.0, 760.0);  // 80..98 deg across 1280 px
  camera.fy = camera.fx * uniform(rng, 0.996, 1.004);
  camera.cx = 639.5 + uniform(rng, -20.0, 20.0);
  camera.cy = 359.5 + uniform(rng, -15.0, 15.0);
  // Strong barrel distortion with k2 and decentring; drawn again until the radial map's slope
  // at the image's corner stays above half of its slope at the centre (a lens whose model
  // was fitted over its image is one-to-one there, with room to spare).
  const double r2 = std::pow(camera.width / (2 * camera.fx), 2) + std::pow(camera.height / (2 * camera.fy), 2);
  do {
    camera.distortion = {uniform(rng, -0.30, -0.18), uniform(rng, 0.02, 0.12), uniform(rng, -0.0015, 0.0015),
                         uniform(rng, -0.0015, 0.0015), 0.0};
  } while (1 + 3 * camera.distortion[0] * r2 + 5 * camera.distortion[1] * r2 * r2 < 0.5);
  // The axes a few centimetres off the lens, as the desk rig's, moved by up to 1.5 cm.
  for (RotationAxis* axis : {&s.truth.pan_axis, &s.truth.tilt_axis}) {
    const Eigen::Vector3d moved(uniform(rng, -0.015, 0.015), uniform(rng, -0.015, 0.015), uniform(rng, -0.015, 0.015));
    *axis = RotationAxis(axis->direction(), axis->point() + moved);
  }
  // A board of 6..10 x 4..7 corners at 0.35..1.2 m, 20..40 % of the image across, turned up to
  // 20 deg about x and 25 about y.
  const int cols = int(uniform(rng, 6, 11));
  const int rows = int(uniform(rng, 4, std::min(cols, 8)));
  const double distance = uniform(rng, 0.35, 1.2);
  const double square = uniform(rng, 0.2, 0.4) * camera.width / camera.fx * distance / (cols + 1 + 2 * s.board_margin_squares);
  s.board = Checkerboard{cols, rows, square};
  s.world_T_board = board_ahead(s.board, distance, uniform(rng, -20.0, 20.0), uniform(rng, -25.0, 25.0));
  s.background_z_m = distance * 1.6;
  s.sensor.pixel_sigma_px = uniform(rng, 0.05, 0.15);
  return s;
}

Scenario with_straight_servos(Scenario s) {
  for (ServoMap* map : {&s.truth.pan_servo, &s.truth.tilt_servo}) *map = straight(*map);
  return s;
}

Scenario with_s_shaped_servos(Scenario s) {
  Rng rng = stream(s.seed, 98);
  for (ServoMap* map : {&s.truth.pan_servo, &s.truth.tilt_servo}) {
    const double sign = uniform(rng, 0, 1) < 0.5 ? -1.0 : 1.0;
    // The terms' sizes at 0.6 of the larger half-travel (pt_eval's full targets reach that far).
    *map = bent(straight(*map), {0.0, sign * uniform(rng, 0.8, 2.0), 0.0, -sign * uniform(rng, 0.3, 0.8)}, 0.6);
  }
  return s;
}

const char* to_string(ServoShape shape) {
  switch (shape) {
    case ServoShape::preset: return "preset";
    case ServoShape::straight: return "straight";
    case ServoShape::s_shaped: return "s-shaped";
  }
  return "?";
}

ServoShape servo_shape_from_string(const std::string& name) {
  for (const ServoShape shape : {ServoShape::preset, ServoShape::straight, ServoShape::s_shaped}) {
    if (name == to_string(shape)) return shape;
  }
  throw InputError("the servos' shape must be preset, straight or s-shaped, not '" + name + "'" +
                   detail::did_you_mean(name, {"preset", "straight", "s-shaped"}));
}

Scenario with_servo_shape(Scenario s, ServoShape shape) {
  switch (shape) {
    case ServoShape::preset: return s;
    case ServoShape::straight: return with_straight_servos(std::move(s));
    case ServoShape::s_shaped: return with_s_shaped_servos(std::move(s));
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
  throw InputError("--depth-noise must be kinect, constant, quadratic or isotropic, not '" + name + "'" +
                   detail::did_you_mean(name, {"kinect", "constant", "quadratic", "isotropic"}));
}

Scenario scenario_by_name(const std::string& name, std::uint64_t seed) {
  if (name == "paper") return paper_scenario(seed);
  if (name == "desk") return desk_scenario(seed);
  if (name == "webcam") return webcam_scenario(seed);
  if (name == "random") return random_scenario(seed);
  if (name == "random-webcam") return random_webcam_scenario(seed);
  throw InputError("unknown preset '" + name + "'" +
                   detail::did_you_mean(name, {"paper", "desk", "webcam", "random", "random-webcam"}) +
                   ": use paper, desk, webcam, random or random-webcam");
}

}  // namespace pantilt::sim
