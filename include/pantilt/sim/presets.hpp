/// @file presets.hpp
/// Known-truth rigs to test and measure against: the paper's set-up (its Table 1) and random
/// plausible home-built rigs. Deterministic for a seed on every platform (the random numbers
/// come straight from std::mt19937_64, whose output the standard fixes; no std distribution).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::sim {

/// The hobby servo the presets assume: `gain_deg_per_us` around 1500 us, limits at
/// +-limit_deg.
inline ServoMap hobby_servo(double limit_deg, double gain_deg_per_us = 0.09, double rest_us = 1500.0) {
  const double half_range_us = limit_deg / gain_deg_per_us;
  return ServoMap(rest_us, deg_to_rad(gain_deg_per_us), rest_us - half_range_us, rest_us + half_range_us);
}

/// The paper's rig (Byun et al. 2018, Table 1), Kinect v2 colour camera, HS-785HB servos of
/// 0.09 deg/us, pan +-90 deg and tilt +-45 deg.
///
/// The Kinect v2 SDK's camera space has x to the left, y up and z forward; our frame is
/// OpenCV's (x right, y down, z forward). The map between them is the proper rotation of
/// 180 deg about z, (x, y, z) -> (-x, -y, z), applied to the directions and the points alike;
/// the table's points are in mm. The directions keep the table's signs (mapped); a larger
/// pulse turns positively about them.
inline PanTiltModel paper_model() {
  const Eigen::Vector3d kinect_to_opencv(-1.0, -1.0, 1.0);
  const Eigen::Vector3d pan_direction_kinect(0.011783038, 0.982956803, -0.183458670);
  const Eigen::Vector3d pan_point_kinect_mm(-82.414993286, -458.764739990, 108.336227417);
  const Eigen::Vector3d tilt_direction_kinect(0.998429941, -0.007633507, -0.055492186);
  const Eigen::Vector3d tilt_point_kinect_mm(-412.069976807, 153.644714355, 22.413515091);
  PinholeCamera camera;
  camera.width = 1920;
  camera.height = 1080;
  camera.fx = camera.fy = 1081.37;
  camera.cx = 959.5;
  camera.cy = 539.5;
  return PanTiltModel{
      RotationAxis(pan_direction_kinect.cwiseProduct(kinect_to_opencv),
                    pan_point_kinect_mm.cwiseProduct(kinect_to_opencv) * 1e-3),
      RotationAxis(tilt_direction_kinect.cwiseProduct(kinect_to_opencv),
                    tilt_point_kinect_mm.cwiseProduct(kinect_to_opencv) * 1e-3),
      hobby_servo(90.0), hobby_servo(45.0), camera};
}

/// A random unit vector within `max_angle_rad` of `nominal` (uniform in angle and azimuth).
inline Eigen::Vector3d skewed(std::mt19937_64& rng, const Eigen::Vector3d& nominal, double max_angle_rad) {
  const Eigen::Vector3d any = nominal.unitOrthogonal();
  const Eigen::AngleAxisd azimuth(uniform(rng, -kPi, kPi), nominal);
  const Eigen::AngleAxisd tip(uniform(rng, 0.0, max_angle_rad), azimuth * any);
  return (tip * nominal).normalized();
}

/// A random plausible home-built rig: pan about camera y (either way up) and tilt about
/// camera x, each skewed by up to 8 deg; axes passing up to 12 cm from the optical centre;
/// a camera of 640..1920 px with a 45..80 deg field of view and mild distortion; servos of 0.07..0.11
/// deg/us around 1400..1600 us, pan +-90 deg, tilt +-45 deg.
inline PanTiltModel random_model(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double pan_sign = uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
  const double tilt_sign = uniform(rng, 0.0, 1.0) < 0.5 ? -1.0 : 1.0;
  const auto offset = [&rng]() {
    return Eigen::Vector3d(uniform(rng, -0.12, 0.12), uniform(rng, -0.12, 0.12), uniform(rng, -0.12, 0.05));
  };
  const Eigen::Vector3d pan_direction = skewed(rng, pan_sign * Eigen::Vector3d::UnitY(), deg_to_rad(8.0));
  const Eigen::Vector3d pan_point = offset();
  const Eigen::Vector3d tilt_direction = skewed(rng, tilt_sign * Eigen::Vector3d::UnitX(), deg_to_rad(8.0));
  const Eigen::Vector3d tilt_point = offset();
  PinholeCamera camera;
  camera.width = int(std::round(uniform(rng, 640.0, 1920.0)));
  camera.height = int(std::round(camera.width * uniform(rng, 0.56, 0.75)));
  camera.fx = camera.width * uniform(rng, 0.6, 1.2);  // 45..80 deg horizontal field of view
  camera.fy = camera.fx * uniform(rng, 0.98, 1.02);
  camera.cx = (camera.width - 1) / 2.0 + uniform(rng, -20.0, 20.0);
  camera.cy = (camera.height - 1) / 2.0 + uniform(rng, -20.0, 20.0);
  // Mild distortion, scaled to the field of view so that the image corner (squared normalised
  // radius r2) moves by at most ~12 %: the distortion map stays one-to-one over the image, as
  // it does for a real lens whose model was fitted over its image.
  const double r2 = std::pow(camera.width / (2 * camera.fx), 2) + std::pow(camera.height / (2 * camera.fy), 2);
  camera.distortion = {uniform(rng, -0.1, 0.06) / r2, uniform(rng, -0.02, 0.02) / (r2 * r2),
                       uniform(rng, -1e-3, 1e-3), uniform(rng, -1e-3, 1e-3),
                       uniform(rng, -0.005, 0.005) / (r2 * r2 * r2)};
  const double pan_gain = uniform(rng, 0.07, 0.11);
  const double tilt_gain = uniform(rng, 0.07, 0.11);
  return PanTiltModel{RotationAxis(pan_direction, pan_point), RotationAxis(tilt_direction, tilt_point),
                       hobby_servo(90.0, pan_gain, uniform(rng, 1400.0, 1600.0)),
                       hobby_servo(45.0, tilt_gain, uniform(rng, 1400.0, 1600.0)), camera};
}

}  // namespace pantilt::sim
