// What further board placements would make of a camera estimated from one placement
// (placement_forecast.hpp).
#include "pantilt/pipeline/placement_forecast.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::pipeline {

std::optional<calib::PlacementForecast> forecast_placements(const calib::Input& input, const calib::Result& result,
                                                            const calib::Options& options) {
  if (!result.camera || !std::isfinite(result.camera->projection.rms_px)) return std::nullopt;
  if (std::any_of(input.frames.begin(), input.frames.end(), [](const calib::Frame& f) { return f.station != 0; })) {
    return std::nullopt;
  }
  if (!result.world_T_board) return std::nullopt;
  const Eigen::Isometry3d& board = *result.world_T_board;
  sim::Scenario s;
  s.name = "forecast";
  s.truth = result.model;
  s.pan_nominal = input.rig.pan_servo;
  s.tilt_nominal = input.rig.tilt_servo;
  s.pan_behaviour = s.tilt_behaviour = {};
  s.board = input.rig.board;
  s.world_T_board = board;
  s.background_z_m = 1.6 * board.translation().z();
  s.sensor.has_depth = false;
  s.sensor.holes_per_frame = 0;
  s.sensor.pixel_sigma_px = result.learned_noise ? result.learned_noise->components.lateral_px : input.noise.pixel_sigma_px;
  // The sweep's shape: its frames that turned pan alone, tilt alone, and both.
  const SweepSplit sweeps = split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us());
  s.pan_frames = std::max(int(sweeps.pan.size()), 2);
  s.tilt_frames = std::max(int(sweeps.tilt.size()), 2);
  s.mixed_frames = int(sweeps.mixed.size());
  calib::Options fit = options;
  fit.method = calib::Method::bundle;
  fit.intrinsics = calib::Intrinsics::refine;
  fit.scale_by_residuals = false;  // noise-free corners: the sigmas from the noise model alone
  fit.learn_noise = false;
  const auto sweep_fit = [&](const std::vector<BoardPlacement>& placements, int& frames) {
    sim::Scenario t = s;
    t.placements = placements;
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(t);
    frames = int(sweep.size());
    return calib::calibrate(input_from_sweep(t, sweep, SweepCorners::truth), fit);
  };
  // The standard placements; where the board cannot come to half its distance wholly in view
  // (a large board, near already), as near as 0.7 of it, else the two turns alone.
  std::vector<std::vector<BoardPlacement>> candidates{standard_placements()};
  candidates.push_back(standard_placements());
  candidates.back().front().distance_factor = 0.7;
  candidates.push_back({standard_placements().begin() + 1, standard_placements().end()});
  try {
    int alone_frames = 0;
    int with_frames = 0;
    const calib::Result alone = sweep_fit({}, alone_frames);
    std::optional<calib::Result> with;
    std::vector<BoardPlacement> chosen;
    for (const std::vector<BoardPlacement>& placements : candidates) {
      try {
        with = sweep_fit(placements, with_frames);
        chosen = placements;
        break;
      } catch (const InputError&) {
        continue;  // a placement out of view: the next candidate
      }
    }
    if (!with || !alone.camera || !with->camera || !(alone.camera->projection.rms_px > 0) || !(calib::point_sigma_mm(alone) > 0)) {
      return std::nullopt;
    }
    calib::PlacementForecast forecast;
    std::ostringstream names;
    for (const BoardPlacement& p : chosen) names << (names.tellp() > 0 ? "," : "") << p.distance_factor << ":" << p.turn_deg;
    forecast.placements = names.str();
    forecast.frames = with_frames - alone_frames;
    forecast.count = int(chosen.size());
    forecast.projection_rms_px =
        result.camera->projection.rms_px * with->camera->projection.rms_px / alone.camera->projection.rms_px;
    forecast.point_mm = calib::point_sigma_mm(result) * calib::point_sigma_mm(*with) / calib::point_sigma_mm(alone);
    return forecast;
  } catch (const Cancelled&) {
    throw;  // the caller's stop, not a forecast that failed
  } catch (const std::exception&) {
    return std::nullopt;  // advice only: a fit that fails costs the calibration nothing
  }
}

}  // namespace pantilt::pipeline
