// The rigid fit and its refinement (not installed): every corner of a frame turned by the same
// angle about the same line, the board rigid; both axes, one angle per servo move and the
// corners' world positions over every frame, residuals whitened by each corner's noise (the
// method overview is calibrate.hpp's). The refinement ties each move's angle to its servo's map
// and fits the maps with everything else.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "internal.hpp"
#include "moves.hpp"
#include "noise_components.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// A servo's map as the refinement starts it (the rigid fit's: gain, backlash, the curve the
/// data chose), whether its backlash is estimated, its own angle scatter (the sigma of
/// ServoMapResidual), and the moves the rigid fit left out of the map (their indices).
struct ServoPrior {
  double gain = 0.0;
  double backlash_us = 0.0;
  bool backlash = false;
  ServoCurve curve;
  double sigma_rad = 0.0;
  std::vector<std::size_t> off_map;
  /// What the free angles told of the bend (ServoFit::sweep_bends): the refinement's angles lean
  /// on the map it is given, so the refined result keeps the free angles' account.
  SweepBends sweep_bends;
};

/// The rigid fit and what a refinement would start its servo maps from.
struct RigidFit {
  Result result;
  std::array<ServoPrior, 2> servo_priors;
  /// Each joint's moves with their solved angles, oriented (a bundle fit starts from them),
  /// and the corners' solved world positions.
  std::array<Moves, 2> moves;
  WorldCorners world;
  /// A learned noise model's residual rows (each corner's across, across, along its ray), for
  /// the next estimate of its components.
  std::vector<ComponentRow> component_rows;
  /// Whether the solve converged; false only for a fit that was only a start (RigidStart), which
  /// may not stand as a result on its own.
  bool converged = true;
};

/// Where a rigid fit starts and what it is.
struct RigidStart {
  /// The closed-form lines (pan, tilt), oriented by the fit.
  std::array<Line, 2> lines;
  /// The refinement: the maps start here and are fitted with everything else.
  std::optional<std::array<ServoPrior, 2>> refine;
  /// Only a start for another fit (the bundle's): stopping short of converging is accepted, as
  /// intrinsics far off may need (a poor first estimate to be refined, or given intrinsics that
  /// are wrong, whose misfit the bundle fit's held-quantity tests then name).
  bool only_a_start = false;
  /// An earlier fit of the same input (other weights) whose lines, angles and corners to start
  /// from instead; nullptr: the closed form's.
  const RigidFit* warm = nullptr;
};

/// The rigid fit (or, with start.refine, the refinement) over every frame.
RigidFit calibrate_rigid(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidStart& start);

}  // namespace pantilt::calib::detail
