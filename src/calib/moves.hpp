// Servo moves (not installed): what tells the two joints apart in the input, each servo's moves
// (a run of frames at one commanded pulse, with the side it arrived from), the gauge a station
// seen only away from rest needs, and the sign convention of an axis.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <utility>
#include <vector>

#include "internal.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/sweeps.hpp"

namespace pantilt::calib::detail {

/// What tells the two joints apart in the input: each frame's pulse for this servo and where
/// it arrived from past left-out frames, its nominal map, and the frames of its own sweep.
struct JointView {
  double Frame::*pulse_us;
  std::optional<double> Frame::*from_us;
  const ServoMap* nominal;
  const std::vector<int>* sweep;
};

std::array<JointView, 2> joint_views(const Input& input, const SweepSplit& sweeps);

/// Turns `line` so that a larger pulse turns positively about it (the sign convention), and
/// returns each sweep frame's turn angle about it, measured from the corners.
std::vector<double> orient_sweep(const Input& input, const JointView& joint, int rest, Line& line);

/// A servo move: a run of consecutive frames with the same commanded pulse.
struct Move {
  double pulse_us = 0.0;
  double approach = 0.0;  ///< +1 arriving from below, -1 from above, 0 never moved (power-on)
  double angle_rad = 0.0;
  /// Held: the rest frame's pose (angle zero by definition), or the gauge of a station seen
  /// only away from rest (pan: its start, the map then gives the station's offset).
  bool fixed = false;
  int station = 0;  ///< of the move's first frame
  int frame = 0;    ///< the move's first frame's number (frames.csv)
  /// Left out of the servo's map: its angle is far from the map the other moves give (a
  /// mistyped pulse, a servo that did not follow; leave_off_map). It still fits the axes.
  bool off_map = false;
};

/// Each frame's move index for one servo, and the moves.
struct Moves {
  std::vector<int> of_frame;
  std::vector<Move> moves;
  /// Stations whose angles are known only up to an offset (the map fit estimates it).
  std::vector<int> offset_stations;
};

/// The moves of one servo over the input's frames (capture order); the rest frame's is fixed.
Moves moves_of(const Input& input, const JointView& joint, int rest);

/// Whether the servo's moves came from both sides (then its backlash is estimated).
bool ran_both_ways(const std::vector<Move>& moves);

/// Leaves move `i` out of the servo's map; the next move's approach, which was taken from
/// move i's pulse, is taken from the move before it instead (the servo came from where it
/// truly was, not from the mistyped pulse).
void leave_off_map(Moves& all, std::size_t i);

/// Gauge of a station seen only away from rest: its board turned about the pan axis and all
/// its pan angles turned back give the same corners, so one of its pan moves is held at its
/// start, and the map fit estimates the station's offset where its pulses overlap the
/// others'. A station whose first pan move it shares with another station is tied already.
void hold_station_gauges(const Input& input, Moves& pan);

/// The sign convention on the solved angles: a larger pulse turns positively about the line
/// (orient's rule over the free moves).
void orient_moves(Line& line, Moves& moves, double rest_us);

/// The pulses a servo was calibrated over: the lowest and highest of every frame's.
std::pair<double, double> calibrated_range(const Input& input, double Frame::*pulse_us);

}  // namespace pantilt::calib::detail
