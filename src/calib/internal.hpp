// Shared pieces of the estimators (not installed).
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/sweeps.hpp"

namespace pantilt::calib::detail {

/// Adds a finding to the result: its data, and its description in Result::warnings.
void add_diagnostic(Result& result, const Diagnostic& diagnostic);

/// Throws InputError naming the option when an Options field cannot be used (checked once,
/// before anything runs).
void check_options(const Options& options);

/// Splits the frames into sweeps (core/sweeps.hpp) and checks the input; throws InputError naming the frame and the problem.
SweepSplit split_and_validate(const Input& input);

/// An axis as a line; the direction's sign is whatever the estimator found.
struct Line {
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

/// The board's corners in the world, by (station, row, col).
using WorldCorners = std::map<std::array<int, 3>, Eigen::Vector3d>;

/// The rest frame's corners (station 0's board), which define the world.
WorldCorners rest_corners(const Input& input, int rest);

/// The rig of two solved lines, the given servo maps and the input's camera.
PanTiltModel model_from(const Input& input, const Line& pan, const Line& tilt, const ServoMap& pan_servo,
                        const ServoMap& tilt_servo);

/// The paper's closed form (Eq. 6 and 7) over `frames` (the sweep and the rest frame).
Line linear_axis(const Input& input, const std::vector<int>& frames);

/// The joint geometric fit of the same parameters (Ceres), started from `start`; the robust
/// loss's scale is Options::robust_scale_sigma times a nominal 1 mm.
Line joint_axis(const Input& input, const std::vector<int>& frames, const Line& start, const Options& options);

/// The angle by which each frame is turned about `line` relative to the rest frame (p_local =
/// A(-angle) p_world), from the mean turn of its corners.
std::vector<double> turn_angles(const Input& input, const std::vector<int>& frames, int rest, const Line& line);

/// The sign convention of an axis (a larger pulse turns positively about its direction), its
/// one home: flips the line and the angles when the angles fall as the pulses rise (their
/// products with the pulses from rest sum below zero); returns whether it flipped.
bool orient(Line& line, std::vector<double>& angles, const std::vector<double>& pulses_us, double rest_us);

}  // namespace pantilt::calib::detail
