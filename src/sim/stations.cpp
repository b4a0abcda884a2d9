// The synthetic rig's stations and sweep (scenario.hpp): whether the board is in view, how far
// each sweep may go, each station's board (turned about a true axis, or placed), and the
// sweep's poses over every station.
#include <algorithm>
#include <cmath>

#include "internal.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim {

using detail::board_of_station;
using detail::board_visible;
using detail::station_zero_ranges;

namespace {

/// The furthest pulse from rest, in steps of 1 us toward `limit_us`, at which every corner is
/// still in view with its margin (the other joint at rest), rounded to the firmware's step.
double furthest_visible_pulse(const Scenario& s, bool pan, double limit_us) {
  const ServoMap& servo = pan ? s.truth.pan_servo : s.truth.tilt_servo;
  const double step = limit_us > servo.rest_us() ? 1.0 : -1.0;
  double pulse = servo.rest_us();
  while ((limit_us - (pulse + step)) * step >= 0.0) {
    const double angle = servo.angle_rad(pulse + step);
    if (!board_visible(s, pan ? angle : 0.0, pan ? 0.0 : angle, 0.01)) break;
    pulse += step;
  }
  return quantise_pulse_us(pulse);
}

/// How `station`'s board is turned from station 0's, given station 0's ranges: the first
/// `stations` about pan, right then left; the `tilt_stations` after them about tilt, up (a
/// larger tilt pulse) then down. Neighbours share 10 deg of their joint's travel.
StationTurn station_turn(const Scenario& s, const SweepRange& pan_range, const SweepRange& tilt_range, int station) {
  if (station <= 0) return {};
  const bool about_pan = station < s.stations;
  const int k = about_pan ? station : station - s.stations + 1;
  const ServoMap& servo = about_pan ? s.truth.pan_servo : s.truth.tilt_servo;
  const SweepRange& range = about_pan ? pan_range : tilt_range;
  const double step =
      std::max(deg_to_rad(5.0), servo.angle_rad(range.high_us) - servo.angle_rad(range.low_us) - deg_to_rad(10.0));
  const double angle = (k % 2 == 1 ? 1.0 : -1.0) * double((k + 1) / 2) * step;
  return about_pan ? StationTurn{angle, 0.0} : StationTurn{0.0, angle};
}

/// The board turned about the true pan axis, then about the true tilt axis at rest.
Eigen::Isometry3d board_turned(const Scenario& s, const StationTurn& by) {
  Eigen::Isometry3d board = s.world_T_board;
  for (const auto& [axis, angle] : {std::pair{&s.truth.tilt_axis, by.tilt_rad}, std::pair{&s.truth.pan_axis, by.pan_rad}}) {
    board = axis->isometry(angle) * board;
  }
  return board;
}

std::vector<std::pair<double, double>> station_zero_plan(const Scenario& s, const SweepRange& pan,
                                                         const SweepRange& tilt) {
  const double pan_rest = s.truth.pan_servo.rest_us();
  const double tilt_rest = s.truth.tilt_servo.rest_us();
  const std::size_t cross = std::size_t(1 + s.pan_frames + s.tilt_frames);
  // The ranges end where the board touches the image's edge with the other joint at rest;
  // at a diagonal pose perspective can push a corner of the board out, so the diagonal poses
  // come in toward rest until all of them see the whole board.
  for (MixedPoses mixed{s.mixed_frames, 1.0};; mixed.fraction *= 0.95) {
    std::vector<std::pair<double, double>> pulses = sweep_plan(pan_rest, tilt_rest, pan, tilt, mixed);
    const bool all_visible = std::all_of(pulses.begin() + std::ptrdiff_t(cross), pulses.end(), [&](const auto& p) {
      return board_visible(s, s.truth.pan_servo.angle_rad(p.first), s.truth.tilt_servo.angle_rad(p.second), 0.01);
    });
    if (all_visible || mixed.fraction < 0.2) return pulses;
  }
}

/// The pan and tilt stations with station 0 (the placements come after them).
int turned_station_count(const Scenario& s) { return std::max(1, s.stations) + std::max(0, s.tilt_stations); }

/// The board of placement `index` (Scenario::placements).
Eigen::Isometry3d board_placed(const Scenario& s, std::size_t index) {
  const BoardPlacement& placement = s.placements.at(index);
  const Checkerboard& b = s.board;
  const Eigen::Vector3d centre = s.world_T_board * (0.5 * (b.corner_m(0, 0) + b.corner_m(b.rows - 1, b.cols - 1)));
  // Turned about its own vertical through its centre, then moved along the line to its centre.
  Eigen::Isometry3d turn = RotationAxis(s.world_T_board.linear().col(1), centre).isometry(deg_to_rad(placement.turn_deg));
  turn.pretranslate((placement.distance_factor - 1.0) * centre);
  return turn * s.world_T_board;
}

}  // namespace

namespace detail {

bool board_visible(const Scenario& s, double pan_rad, double tilt_rad, double margin) {
  const PinholeCamera& camera = s.truth.camera;
  const double sq = s.board.square_m;
  const double m = s.board_margin_squares * sq;
  const Eigen::Vector2d low(-sq - m, -sq - m);
  const Eigen::Vector2d high(s.board.cols * sq + m, s.board.rows * sq + m);
  constexpr int kSamples = 8;  // along each side of the outline (distortion bends it)
  for (int side = 0; side < 4; ++side) {
    for (int i = 0; i <= kSamples; ++i) {
      const double f = double(i) / kSamples;
      const Eigen::Vector2d q = side == 0 ? Eigen::Vector2d(low.x() + f * (high.x() - low.x()), low.y())
                                : side == 1 ? Eigen::Vector2d(low.x() + f * (high.x() - low.x()), high.y())
                                : side == 2 ? Eigen::Vector2d(low.x(), low.y() + f * (high.y() - low.y()))
                                            : Eigen::Vector2d(high.x(), low.y() + f * (high.y() - low.y()));
      const Eigen::Vector3d p =
          s.truth.camera_from_world(s.world_T_board * Eigen::Vector3d(q.x(), q.y(), 0.0), pan_rad, tilt_rad);
      if (p.z() <= 0.0) return false;
      const Eigen::Vector2d pixel = camera.project(p);
      if (pixel.x() < margin * camera.width || pixel.x() > (1 - margin) * camera.width ||
          pixel.y() < margin * camera.height || pixel.y() > (1 - margin) * camera.height) {
        return false;
      }
    }
  }
  return true;
}

std::pair<SweepRange, SweepRange> station_zero_ranges(const Scenario& s) {
  return {SweepRange{furthest_visible_pulse(s, true, s.truth.pan_servo.min_us()),
                     furthest_visible_pulse(s, true, s.truth.pan_servo.max_us()), s.pan_frames},
          SweepRange{furthest_visible_pulse(s, false, s.truth.tilt_servo.min_us()),
                     furthest_visible_pulse(s, false, s.truth.tilt_servo.max_us()), s.tilt_frames}};
}

Eigen::Isometry3d board_of_station(const Scenario& s, const SweepRange& pan_range, const SweepRange& tilt_range,
                                   int station) {
  if (station >= turned_station_count(s)) return board_placed(s, std::size_t(station - turned_station_count(s)));
  return board_turned(s, station_turn(s, pan_range, tilt_range, station));
}

}  // namespace detail

int station_count(const Scenario& s) { return turned_station_count(s) + int(s.placements.size()); }

double nearer_placement_factor(const Scenario& s) {
  // At rest the camera's frame is the world's.
  std::vector<Eigen::Vector2d> at_rest;
  for (int r = 0; r < s.board.rows; ++r) {
    for (int c = 0; c < s.board.cols; ++c) at_rest.push_back(s.truth.camera.project(s.world_T_board * s.board.corner_m(r, c)));
  }
  return distance_placement_factor(at_rest, s.board.cols, s.truth.camera.width, s.truth.camera.height);
}

std::vector<StationTurn> station_turns(const Scenario& s) {
  std::vector<StationTurn> turns{StationTurn{}};
  if (station_count(s) <= 1) return turns;
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  for (int station = 1; station < turned_station_count(s); ++station) turns.push_back(station_turn(s, pan_range, tilt_range, station));
  turns.resize(std::size_t(station_count(s)));
  return turns;
}

Eigen::Isometry3d station_board(const Scenario& s, int station) {
  if (station <= 0) return s.world_T_board;
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  return board_of_station(s, pan_range, tilt_range, station);
}

Scenario at_station(const Scenario& s, int station) {
  Scenario moved = s;
  moved.world_T_board = station_board(s, station);
  return moved;
}

std::vector<SweepPose> sweep_poses(const Scenario& s) {
  // Station 0's plan and each further station's: the board turned by a joint's angle sees the
  // same as station 0's board with that joint that much less, so its ranges are station 0's
  // moved by it.
  const auto [pan_range, tilt_range] = station_zero_ranges(s);
  std::vector<SweepPose> poses;
  for (const auto& [pan_us, tilt_us] : station_zero_plan(s, pan_range, tilt_range)) poses.push_back({pan_us, tilt_us, 0});
  for (int station = 1; station < turned_station_count(s); ++station) {
    const StationTurn turn = station_turn(s, pan_range, tilt_range, station);
    // The pulses that turn the camera onto this station's board, and its ranges about them,
    // within the servo's limits; a station whose sweep the limits would cut to less than half
    // of station 0's is refused, never swept over a degenerate range.
    const bool about_pan = station < s.stations;
    const auto moved = [&](const ServoMap& servo, const SweepRange& range, double angle_rad) {
      // The pulse at the angle `angle_rad` beyond `pulse_us` on the true map, within the limits.
      const auto turned = [&](double pulse_us) {
        return quantise_pulse_us(std::clamp(servo.pulse_us(servo.angle_rad(pulse_us) + angle_rad), servo.min_us(), servo.max_us()));
      };
      const SweepRange swept{turned(range.low_us), turned(range.high_us), range.frames};
      if (swept.high_us - swept.low_us < (range.high_us - range.low_us) / 2) {
        std::ostringstream problem;
        problem << "station " << station << " (the board turned " << rad_to_deg(angle_rad) << " deg about the "
                << (about_pan ? "pan" : "tilt") << " axis) would sweep " << (about_pan ? "pan " : "tilt ") << swept.low_us
                << ".." << swept.high_us << " us, cut by the servo's limits " << servo.min_us() << ".." << servo.max_us()
                << " us to less than half of station 0's range: "
                << (about_pan ? "--stations " + std::to_string(station)
                              : "--tilt-stations " + std::to_string(station - std::max(1, s.stations)))
                << " at most for this rig";
        throw InputError(problem.str());
      }
      return std::pair{turned(servo.rest_us()), swept};
    };
    const auto [pan_centre, pan_moved] = moved(s.truth.pan_servo, pan_range, turn.pan_rad);
    const auto [tilt_centre, tilt_moved] = moved(s.truth.tilt_servo, tilt_range, turn.tilt_rad);
    for (const auto& [pan_us, tilt_us] : sweep_plan(pan_centre, tilt_centre, pan_moved, tilt_moved)) {
      poses.push_back({pan_us, tilt_us, station});
    }
  }
  // Each placement: planned as station 0's for that board (its rest pose a later return to
  // rest: the rest frame, the world's, is station 0's).
  for (std::size_t k = 0; k < s.placements.size(); ++k) {
    const int station = turned_station_count(s) + int(k);
    Scenario placed = s;
    placed.world_T_board = board_placed(s, k);
    if (!board_visible(placed, 0.0, 0.0, 0.01)) {
      std::ostringstream problem;
      problem << "board placement " << k + 1 << " (" << s.placements[k].distance_factor << " of the distance, turned "
              << s.placements[k].turn_deg << " deg): the board is not wholly in view at rest";
      throw InputError(problem.str());
    }
    const auto [placed_pan, placed_tilt] = station_zero_ranges(placed);
    const std::vector<std::pair<double, double>> plan = station_zero_plan(placed, placed_pan, placed_tilt);
    for (const auto& [pan_us, tilt_us] : plan) poses.push_back({pan_us, tilt_us, station});
  }
  return poses;
}

std::vector<std::pair<double, double>> sweep_pulses(const Scenario& s) {
  std::vector<std::pair<double, double>> pulses;
  for (const SweepPose& pose : sweep_poses(s)) pulses.push_back({pose.pan_us, pose.tilt_us});
  return pulses;
}

}  // namespace pantilt::sim
