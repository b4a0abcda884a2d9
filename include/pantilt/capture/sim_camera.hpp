/// @file sim_camera.hpp
/// The synthetic rig as a live camera (camera.hpp's "sim:" source is this with pt_fwsim's
/// widths file as the pulse source).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "pantilt/capture/camera.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::capture {

/// The synthetic rig as a camera: each grab takes the pulses `pulses_us()` returns (pan, tilt),
/// moves the scenario's true servos there (from power-on), and renders the frame; truth_yaml()
/// holds the truth of every frame grabbed. `source` names the pulses' origin in description().
/// The "sim:" source is this with pt_fwsim's widths file.
std::unique_ptr<Camera> make_sim_camera(const sim::Scenario& scenario, std::function<std::pair<double, double>()> pulses_us,
                                        const std::string& source);

}  // namespace pantilt::capture
