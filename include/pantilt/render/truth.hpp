/// @file truth.hpp
/// The synthetic rig to and from a dataset's truth.yaml (io/truth_file.hpp's format).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "pantilt/sim/scenario.hpp"

namespace pantilt::render {

/// truth.yaml: the true calibration (a calibration file pt_aim reads), then a `truth:` section
/// with the preset, seed, the servos' behaviour, the sensor, the board's pose and each frame's
/// true angles.
std::string format_truth(const sim::Scenario& scenario, const std::vector<sim::FrameObservation>& frames);

/// The synthetic rig a dataset with truth.yaml was made from (by pt_sim or a sim: camera), as
/// far as later runs on it need: the preset and seed, then the file's true model (axes, servo
/// gains and backlash, limits, camera), the servos' behaviour, the board's pose, the sensor,
/// and rig.yaml's board and nominal servos. Throws InputError naming file, line and key.
sim::Scenario read_truth(const std::filesystem::path& dataset);

}  // namespace pantilt::render
