/// @file placement_forecast.hpp
/// What further board placements, or more diagonal poses, would make of a camera the sweep
/// estimated from one placement (issue 33): the fit's own camera, rig, board and noise, swept again in simulation
/// noise-free, alone and with the standard placements (nearer, turned 45 deg each way; a board
/// that cannot come to half its distance wholly in view at 0.7 of it, else the turns alone), each
/// fitted by the bundle method with its camera refined; the ratio of their uncertainties
/// (projection RMS, axes' points and directions) scales the fit's own. A forecast, not a measurement: the
/// simulated sweep is planned as pt_sim and a live session plan it, not as the dataset's was.
#pragma once

#include <optional>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::pipeline {

/// The forecasts for `result`, the bundle fit of `input` with its camera refined: of further
/// placements, and of more diagonal poses at the one placement (twice the sweep's, at least 8),
/// both against one simulated sweep as it was. Both empty when the camera was not refined or the
/// input saw more than one placement; either empty when it cannot be simulated (a board that
/// would not be wholly in view, a fit that fails).
struct FrameForecasts {
  std::optional<calib::PlacementForecast> placements;
  std::optional<calib::DiagonalForecast> diagonals;
};
FrameForecasts forecast_frames(const calib::Input& input, const calib::Result& result, const calib::Options& options);

}  // namespace pantilt::pipeline
