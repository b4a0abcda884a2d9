// Servo moves (moves.hpp).
#include "moves.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace pantilt::calib::detail {

std::array<JointView, 2> joint_views(const Input& input, const SweepSplit& sweeps) {
  return {{{&Frame::pan_us, &Frame::pan_from_us, &input.rig.pan_servo, &sweeps.pan},
           {&Frame::tilt_us, &Frame::tilt_from_us, &input.rig.tilt_servo, &sweeps.tilt}}};
}

std::vector<double> orient_sweep(const Input& input, const JointView& joint, int rest, Line& line) {
  std::vector<double> angles = turn_angles(input, *joint.sweep, rest, line);
  std::vector<double> pulses;
  for (const int k : *joint.sweep) pulses.push_back(input.frames[std::size_t(k)].*joint.pulse_us);
  orient(line, angles, pulses, joint.nominal->rest_us());
  return angles;
}

Moves moves_of(const Input& input, const JointView& joint, int rest) {
  Moves m;
  double commanded = joint.nominal->rest_us();
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    const double pulse = f.*joint.pulse_us;
    // A move at a frame left out of the input: it arrived from there.
    const std::optional<double>& moved_from = f.*joint.from_us;
    if (m.moves.empty() || pulse != commanded || moved_from) {
      const double origin = moved_from.value_or(commanded);
      Move move;
      move.pulse_us = pulse;
      move.station = f.station;
      move.frame = f.frame;
      move.approach = pulse > origin ? 1.0 : pulse < origin ? -1.0 : 0.0;
      m.moves.push_back(move);
      commanded = pulse;
    }
    m.of_frame.push_back(int(m.moves.size()) - 1);
  }
  m.moves[std::size_t(m.of_frame[std::size_t(rest)])].fixed = true;
  return m;
}

bool ran_both_ways(const std::vector<Move>& moves) {
  double first = 0.0;
  for (const Move& m : moves) {
    if (m.fixed || m.approach == 0.0) continue;
    if (first != 0.0 && m.approach != first) return true;
    first = m.approach;
  }
  return false;
}

void leave_off_map(Moves& all, std::size_t i) {
  all.moves[i].off_map = true;
  if (i == 0 || i + 1 >= all.moves.size()) return;
  Move& next = all.moves[i + 1];
  const double origin = all.moves[i - 1].pulse_us;
  if (next.approach != 0.0 && next.pulse_us != origin) next.approach = next.pulse_us > origin ? 1.0 : -1.0;
}

void hold_station_gauges(const Input& input, Moves& pan) {
  std::map<int, std::size_t> first_frame;
  for (std::size_t k = 0; k < input.frames.size(); ++k) first_frame.emplace(input.frames[k].station, k);
  for (const auto& [station, k] : first_frame) {
    if (station == 0) continue;
    const int move = pan.of_frame[k];
    bool shared = false;
    for (std::size_t i = 0; i < input.frames.size(); ++i) {
      shared = shared || (pan.of_frame[i] == move && input.frames[i].station != station);
    }
    if (shared) continue;
    pan.moves[std::size_t(move)].fixed = true;
    pan.offset_stations.push_back(station);
  }
}

void orient_moves(Line& line, Moves& moves, double rest_us) {
  std::vector<double> angles;
  std::vector<double> pulses;
  for (const Move& m : moves.moves) {
    if (m.fixed) continue;
    angles.push_back(m.angle_rad);
    pulses.push_back(m.pulse_us);
  }
  if (!orient(line, angles, pulses, rest_us)) return;
  for (Move& m : moves.moves) m.angle_rad = -m.angle_rad;
}

std::pair<double, double> calibrated_range(const Input& input, double Frame::*pulse_us) {
  double low = HUGE_VAL;
  double high = -HUGE_VAL;
  for (const Frame& f : input.frames) {
    low = std::min(low, f.*pulse_us);
    high = std::max(high, f.*pulse_us);
  }
  return {low, high};
}

}  // namespace pantilt::calib::detail
