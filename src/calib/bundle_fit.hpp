// The bundle fit (not installed): from the rigid fit, what the camera measured, every corner's
// pixel (and on RGB-D its depth) through the whole rig and the camera: the board's pose at rest
// (each station's), both axes, an angle per servo move and, when refined, the camera (the
// method overview is calibrate.hpp's).
#pragma once

#include <array>
#include <map>
#include <vector>

#include "moves.hpp"
#include "noise_components.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "rigid_fit.hpp"

namespace pantilt::calib::detail {

/// The bundle fit and what a refit with other weights starts from.
struct BundleFit {
  Result result;
  std::array<Moves, 2> moves;
  std::array<std::array<double, 6>, 2> lines{};
  std::map<int, std::array<double, 6>> boards;
  std::array<double, 9> camera{};
  /// A learned noise model's residual rows: each corner's two pixel rows (px, whitened by the
  /// shape of its own covariance), and its depth's (m). Empty when the fit fell back to the
  /// rigid fit's result.
  std::vector<ComponentRow> component_rows;
};

/// The bundle fit, started from the rigid fit's lines and angles (or from an earlier bundle
/// fit's solution, `warm`): every corner's pixel through the full model and the camera, weighed
/// by `noise`. Throws InputError when a corner has no pixel.
BundleFit calibrate_bundle(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid,
                           const NoiseModel& noise, const BundleFit* warm = nullptr);

}  // namespace pantilt::calib::detail
