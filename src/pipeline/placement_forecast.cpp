// What further board placements, or more diagonal poses, would make of a camera estimated from
// one placement (placement_forecast.hpp).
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
namespace {

/// The fit's own rig, camera, board at rest, learned noise and sweep shape as a scenario, and the
/// fit that forecasts use; empty under the header's conditions.
struct ForecastBase {
  sim::Scenario scenario;
  calib::Options fit;
};

std::optional<ForecastBase> forecast_base(const calib::Input& input, const calib::Result& result,
                                          const calib::Options& options) {
  if (!result.camera || !std::isfinite(result.camera->projection.rms_px)) return std::nullopt;
  if (std::any_of(input.frames.begin(), input.frames.end(), [](const calib::Frame& f) { return f.station != 0; })) {
    return std::nullopt;
  }
  if (!result.world_T_board) return std::nullopt;
  const Eigen::Isometry3d& board = *result.world_T_board;
  ForecastBase base;
  sim::Scenario& s = base.scenario;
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
  base.fit = options;
  base.fit.method = calib::Method::bundle;
  base.fit.intrinsics = calib::Intrinsics::refine;
  base.fit.scale_by_residuals = false;  // noise-free corners: the sigmas from the noise model alone
  base.fit.learn_noise = false;
  return base;
}

/// The base's sweep in simulation, noise-free, fitted as the base says; `frames`: its count.
calib::Result sweep_fit(const ForecastBase& base, const sim::Scenario& s, int& frames) {
  const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
  frames = int(sweep.size());
  return calib::calibrate(input_from_sweep(s, sweep, SweepCorners::truth), base.fit);
}

/// The ratios of two fits' projection RMS and axes' point and direction sigmas, which scale the
/// fit's own.
struct Ratios {
  double projection = 0.0;
  double point = 0.0;
  double direction = 0.0;
};

/// Empty when either fit has none of them.
std::optional<Ratios> forecast_ratios(const calib::Result& alone, const calib::Result& with) {
  if (!alone.camera || !with.camera || !(alone.camera->projection.rms_px > 0) || !(calib::point_sigma_mm(alone) > 0) ||
      !(calib::direction_sigma_deg(alone) > 0)) {
    return std::nullopt;
  }
  return Ratios{with.camera->projection.rms_px / alone.camera->projection.rms_px,
                calib::point_sigma_mm(with) / calib::point_sigma_mm(alone),
                calib::direction_sigma_deg(with) / calib::direction_sigma_deg(alone)};
}

/// A forecast's uncertainties: the fit's own scaled by the ratios.
template <typename Forecast>
void scale_forecast(const calib::Result& result, const Ratios& ratios, Forecast& forecast) {
  forecast.projection_rms_px = result.camera->projection.rms_px * ratios.projection;
  forecast.point_mm = calib::point_sigma_mm(result) * ratios.point;
  forecast.direction_deg = calib::direction_sigma_deg(result) * ratios.direction;
}

}  // namespace

namespace {

/// The standard placements after `alone`, the first at the distance a live session asks for
/// (distance_placement_factor of the board as the fit sees it at rest); should one still not be
/// wholly in view, the two turns alone.
std::optional<calib::PlacementForecast> placements_after(const ForecastBase& base, const calib::Result& alone,
                                                         int alone_frames, const calib::Result& result) {
  std::vector<std::vector<BoardPlacement>> candidates{standard_placements()};
  candidates.back().front().distance_factor = sim::nearer_placement_factor(base.scenario);
  candidates.push_back({standard_placements().begin() + 1, standard_placements().end()});
  int with_frames = 0;
  std::optional<calib::Result> with;
  std::vector<BoardPlacement> chosen;
  for (const std::vector<BoardPlacement>& placements : candidates) {
    try {
      sim::Scenario s = base.scenario;
      s.placements = placements;
      with = sweep_fit(base, s, with_frames);
      chosen = placements;
      break;
    } catch (const InputError&) {
      continue;  // a placement out of view: the next candidate
    }
  }
  if (!with) return std::nullopt;
  const std::optional<Ratios> ratios = forecast_ratios(alone, *with);
  if (!ratios) return std::nullopt;
  calib::PlacementForecast forecast;
  std::ostringstream names;
  for (const BoardPlacement& p : chosen) names << (names.tellp() > 0 ? "," : "") << p.distance_factor << ":" << p.turn_deg;
  forecast.placements = names.str();
  forecast.frames = with_frames - alone_frames;
  forecast.count = int(chosen.size());
  scale_forecast(result, *ratios, forecast);
  return forecast;
}

/// Twice the sweep's diagonal poses (at least 8) after `alone`.
std::optional<calib::DiagonalForecast> diagonals_after(const ForecastBase& base, const calib::Result& alone,
                                                       int alone_frames, const calib::Result& result) {
  sim::Scenario s = base.scenario;
  s.mixed_frames = std::max(8, 2 * s.mixed_frames);
  int with_frames = 0;
  const calib::Result with = sweep_fit(base, s, with_frames);
  const std::optional<Ratios> ratios = forecast_ratios(alone, with);
  if (!ratios) return std::nullopt;
  calib::DiagonalForecast forecast;
  forecast.poses = s.mixed_frames;
  forecast.frames = with_frames - alone_frames;
  scale_forecast(result, *ratios, forecast);
  return forecast;
}

}  // namespace

FrameForecasts forecast_frames(const calib::Input& input, const calib::Result& result, const calib::Options& options) {
  FrameForecasts forecasts;
  const std::optional<ForecastBase> base = forecast_base(input, result, options);
  if (!base) return forecasts;
  // The sweep as it was, once; each forecast is advice: a fit that fails costs the calibration
  // nothing (that forecast stays empty), but a caller's Cancelled stops it.
  std::optional<calib::Result> alone;
  int alone_frames = 0;
  const auto advice = [&](const auto& forecast) -> decltype(forecast(*base, *alone, alone_frames, result)) {
    try {
      if (!alone) alone = sweep_fit(*base, base->scenario, alone_frames);
      return forecast(*base, *alone, alone_frames, result);
    } catch (const Cancelled&) {
      throw;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  };
  forecasts.placements = advice(placements_after);
  forecasts.diagonals = advice(diagonals_after);
  return forecasts;
}

}  // namespace pantilt::pipeline
