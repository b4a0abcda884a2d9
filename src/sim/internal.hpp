// Pieces the synthetic rig's files share (not installed): whether the board is in view, station
// 0's sweep ranges, and where a station's board stands.
#pragma once

#include <Eigen/Geometry>
#include <utility>

#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim::detail {

/// Whether the whole board, its white margin included, is in the image with a `margin`
/// (fraction of the image size) to spare: a detector needs the outer squares' edges.
bool board_visible(const Scenario& s, double pan_rad, double tilt_rad, double margin);

/// Station 0's sweep ranges: as far from rest as the whole board stays in view.
std::pair<SweepRange, SweepRange> station_zero_ranges(const Scenario& s);

/// Station `station`'s board: station 0's, turned (pan and tilt stations) or placed.
Eigen::Isometry3d board_of_station(const Scenario& s, const SweepRange& pan_range, const SweepRange& tilt_range,
                                   int station);

}  // namespace pantilt::sim::detail
