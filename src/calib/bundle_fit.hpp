// The bundle fit (not installed): from the rigid fit, what the camera measured, every corner's
// pixel (and on RGB-D its depth) through the whole rig and the camera: the board's pose at rest
// (each station's), both axes, an angle per servo move and, when refined, the camera (the
// method overview is calibrate.hpp's).
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <vector>

#include "moves.hpp"
#include "noise_components.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "rigid_fit.hpp"

namespace pantilt::calib::detail {

/// Held quantities a bundle fit frees besides those its options free, to see whether a misfit
/// is due to them: camera parameters (fx, fy, cx, cy, k1, k2, p1, p2, k3) and the board's scale.
struct Freed {
  std::array<bool, 9> camera{};
  bool board_scale = false;
  bool any() const {
    return board_scale || std::any_of(camera.begin(), camera.end(), [](bool freed) { return freed; });
  }
};

/// The bundle fit and what a refit with other weights starts from.
struct BundleFit {
  Result result;
  std::array<Moves, 2> moves;
  std::array<std::array<double, 6>, 2> lines{};
  std::map<int, std::array<double, 6>> boards;
  std::array<double, 9> camera{};
  double board_scale = 1.0;
  /// The whitened residuals' sum of squares at the solution (robust loss applied), and the
  /// 1-sigma of each camera parameter and of the board's scale (0: held).
  double cost = 0.0;
  /// The fit did not converge with the camera held: `result` is the rigid fit's (told so).
  bool fell_back = false;
  std::array<double, 9> camera_sigma{};
  double board_scale_sigma = 0.0;
  /// A learned noise model's residual rows: each corner's two pixel rows (px, whitened by the
  /// shape of its own covariance), and its depth's (m). Empty when the fit fell back to the
  /// rigid fit's result.
  std::vector<ComponentRow> component_rows;
};

/// The bundle fit, started from the rigid fit's lines and angles (or from an earlier bundle
/// fit's solution, `warm`): every corner's pixel through the full model and the camera, weighed
/// by `noise`, the quantities `freed` fitted besides the options' own. Throws InputError when a
/// corner has no pixel.
BundleFit calibrate_bundle(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid,
                           const NoiseModel& noise, const BundleFit* warm = nullptr, const Freed& freed = {});

}  // namespace pantilt::calib::detail
