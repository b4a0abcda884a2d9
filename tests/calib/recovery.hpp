// Test helpers for the calibration tests: what noise-free input must give back, and a second
// board station added by hand.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <vector>

#include "calib/sweep_input.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::calib {

/// Axes to 1e-6 rad and 1 um, gains to 1e-6 (unless `gains` is false: the per-sweep methods'
/// lines): what noise-free input gives back.
inline void expect_recovered(const Result& r, const sim::Scenario& s, const std::string& where, bool gains = true) {
  EXPECT_LT(direction_error_deg(r.model.pan_axis, s.truth.pan_axis), rad_to_deg(1e-6)) << where;
  EXPECT_LT(direction_error_deg(r.model.tilt_axis, s.truth.tilt_axis), rad_to_deg(1e-6)) << where;
  EXPECT_LT(point_error_mm(r.model.pan_axis, s.truth.pan_axis), 1e-3) << where;
  EXPECT_LT(point_error_mm(r.model.tilt_axis, s.truth.tilt_axis), 1e-3) << where;
  if (!gains) return;
  EXPECT_NEAR(r.model.pan_servo.gain_rad_per_us() / s.truth.pan_servo.gain_rad_per_us(), 1.0, 1e-6) << where;
  EXPECT_NEAR(r.model.tilt_servo.gain_rad_per_us() / s.truth.tilt_servo.gain_rad_per_us(), 1.0, 1e-6) << where;
}

/// The input calibrated by `method`, with the other options' defaults.
inline Result calibrate_by(const Input& input, Method method) {
  Options options;
  options.method = method;
  return calibrate(input, options);
}

/// Which rig and method a failure is about.
inline std::string where_of(const sim::Scenario& s, Method method) {
  return s.name + " seed " + std::to_string(s.seed) + " " + to_string(method);
}

/// A second board station: the scenario's board turned about the true pan axis by
/// `station_deg`, seen by a pan sweep of `half_deg` either side of it (tilt at rest, 13
/// frames) and a tilt sweep of +-8 deg with pan there (7 frames), appended to `input` as
/// station 1 (noise-free corners and pixels).
inline void add_station(const sim::Scenario& s, double station_deg, double half_deg, Input& input) {
  sim::Scenario moved = s;
  moved.world_T_board = s.truth.pan_axis.isometry(deg_to_rad(station_deg)) * s.world_T_board;
  std::vector<sim::FrameObservation> frames;
  const ServoMap& pan_map = s.truth.pan_servo;
  const ServoMap& tilt_map = s.truth.tilt_servo;
  const auto observe = [&](double pan_rad, double tilt_rad) {
    const double pan_us = pan_map.pulse_us(pan_rad);
    const double tilt_us = tilt_map.pulse_us(tilt_rad);
    frames.push_back(sim::observe_frame(moved, int(input.frames.size() + frames.size()), pan_us, tilt_us,
                                        {pan_map.angle_rad(pan_us), tilt_map.angle_rad(tilt_us)}, sim::kCornerStream));
  };
  for (int i = 0; i < 13; ++i) observe(deg_to_rad(station_deg - half_deg + 2 * half_deg * i / 12.0), 0.0);
  for (int i = 0; i < 7; ++i) observe(deg_to_rad(station_deg), deg_to_rad(-8.0 + 16.0 * i / 6.0));
  for (Frame f : input_from(moved, frames, /*noisy=*/false).frames) {
    f.station = 1;
    input.frames.push_back(f);
  }
}

/// The largest true pan angle of a sweep's frames, deg.
inline double widest_pan_deg(const std::vector<sim::FrameObservation>& sweep) {
  double widest = 0.0;
  for (const sim::FrameObservation& f : sweep) widest = std::max(widest, rad_to_deg(f.true_angles.pan_rad));
  return widest;
}

}  // namespace pantilt::calib
