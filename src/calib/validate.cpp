// Input checks and the split into sweeps. Refused, each with a message naming the frame:
// no rest frame; a rest frame without every corner; corners missing (under half) or
// non-finite; a corner index off the board; a sweep of fewer than 5 frames or under 10 deg;
// a sweep whose frames show the board where the rest frame does (a servo that did not turn
// the camera, a camera whose image did not change); three or more of a sweep's frames in a
// row whose board stays put while their pulses step on (a servo that stopped following its
// pulses partway); two frames of different pulses with the
// very same corners (a repeated image); a board whose corner order flips against the rest
// frame (another station's: against that station's first frame); corners spaced unlike the
// board; a rest frame not at station 0; a station whose pulses, for either servo, overlap no
// other station's. Every method takes these checks.
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <map>
#include <iomanip>
#include <sstream>

#include "internal.hpp"
#include "pantilt/core/detail/robust.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib::detail {
namespace {

std::string frame_name(const Frame& f) { return "frame " + std::to_string(f.frame); }

/// The mean vector between neighbouring corners along the columns and along the rows, and
/// the median spacing, of one frame.
/// Which way a frame's board runs: summed steps to the next column and row, in 3D and, where
/// the detector's pixels are known, in the image.
struct BoardAxes {
  Eigen::Vector3d along_cols = Eigen::Vector3d::Zero();
  Eigen::Vector3d along_rows = Eigen::Vector3d::Zero();
  Eigen::Vector2d along_cols_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d along_rows_px = Eigen::Vector2d::Zero();
  bool has_pixels = true;
  double median_spacing_m = 0.0;
};

BoardAxes board_axes(const Frame& frame) {
  std::map<std::pair<int, int>, const CornerMeasurement*> at;
  for (const CornerMeasurement& c : frame.corners) at[{c.row, c.col}] = &c;
  BoardAxes axes;
  std::vector<double> spacing;
  for (const auto& [index, c] : at) {
    axes.has_pixels = axes.has_pixels && c->pixel.allFinite();
    const auto right = at.find({index.first, index.second + 1});
    const auto below = at.find({index.first + 1, index.second});
    if (right != at.end()) {
      axes.along_cols += right->second->camera_m - c->camera_m;
      axes.along_cols_px += right->second->pixel - c->pixel;
      spacing.push_back((right->second->camera_m - c->camera_m).norm());
    }
    if (below != at.end()) {
      axes.along_rows += below->second->camera_m - c->camera_m;
      axes.along_rows_px += below->second->pixel - c->pixel;
      spacing.push_back((below->second->camera_m - c->camera_m).norm());
    }
  }
  if (!spacing.empty()) axes.median_spacing_m = pantilt::detail::median(spacing);
  return axes;
}

void check_sweep(const Input& input, const std::vector<int>& sweep, const char* name, const ServoMap& servo, bool pan) {
  if (sweep.size() < std::size_t(kMinSweepFrames)) {
    std::ostringstream message;
    message << "the " << name << " sweep has " << sweep.size()
            << " frames; at least " << kMinSweepFrames << " are needed (frames with the other servo at its rest pulse)";
    throw InputError(message.str());
  }
  double low = 0.0;
  double high = 0.0;
  for (const int k : sweep) {
    const Frame& f = input.frames[std::size_t(k)];
    const double angle = servo.angle_rad(pan ? f.pan_us : f.tilt_us);
    low = std::min(low, angle);
    high = std::max(high, angle);
  }
  if (rad_to_deg(high - low) < kMinSweepSpan_deg) {
    std::ostringstream message;
    message << "the " << name << " sweep covers " << rad_to_deg(high - low)
            << " deg (nominal); at least " << kMinSweepSpan_deg << " deg are needed to tell where the axis is";
    throw InputError(message.str());
  }
}

/// The RMS distance between the corners two frames share (m), and how many they share.
std::pair<double, int> corner_distance(const Frame& a, const Frame& b) {
  std::map<std::pair<int, int>, Eigen::Vector3d> at;
  for (const CornerMeasurement& c : a.corners) at[{c.row, c.col}] = c.camera_m;
  double squares = 0.0;
  int shared = 0;
  for (const CornerMeasurement& c : b.corners) {
    const auto found = at.find({c.row, c.col});
    if (found == at.end()) continue;
    squares += (c.camera_m - found->second).squaredNorm();
    ++shared;
  }
  return {shared > 0 ? std::sqrt(squares / shared) : 0.0, shared};
}

/// The corners' mean distance from the camera (m): what a turn's angle scales to their move,
/// an axis passing near the camera.
double mean_range_m(const Frame& frame) {
  double range_m = 0.0;
  for (const CornerMeasurement& c : frame.corners) range_m += c.camera_m.norm() / double(frame.corners.size());
  return range_m;
}

/// A servo that did not turn the camera, or a camera whose image did not change: over its
/// sweep, the corners stay where the rest frame sees them. Their largest move is compared with
/// what the nominal turn would give them (the angle times their range: an axis passes near the
/// camera), and a tenth of that is far more than any noise.
void check_sweep_moves(const Input& input, const std::vector<int>& sweep, int rest, const char* name,
                       const ServoMap& servo, bool pan) {
  const Frame& rest_frame = input.frames[std::size_t(rest)];
  const double range_m = mean_range_m(rest_frame);
  double moved_m = 0.0;
  double expected_m = 0.0;
  double low_us = HUGE_VAL;
  double high_us = -HUGE_VAL;
  for (const int k : sweep) {
    const Frame& f = input.frames[std::size_t(k)];
    const double pulse = pan ? f.pan_us : f.tilt_us;
    low_us = std::min(low_us, pulse);
    high_us = std::max(high_us, pulse);
    moved_m = std::max(moved_m, corner_distance(rest_frame, f).first);
    expected_m = std::max(expected_m, std::abs(servo.angle_rad(pulse)) * range_m);
  }
  if (moved_m >= 0.1 * expected_m) return;
  std::ostringstream message;
  message << std::fixed << std::setprecision(1) << "the " << name << " servo did not turn the camera: over its sweep's "
          << sweep.size() << " frames (" << low_us << ".." << high_us << " us) the board's corners stay within "
          << moved_m * 1e3 << " mm of where the rest frame sees them, where the nominal turn would move them about "
          << expected_m * 1e3 << " mm; is the " << name << " servo powered and connected, and did the camera's image change (a frozen "
          << "stream, or every frame a copy of one)?";
  throw InputError(message.str());
}

/// A servo that stopped following its pulses partway (stalled, at its mechanical stop, or
/// unpowered): three or more of its sweep's frames in a row, in capture order, whose corners
/// stay within a tenth of what the nominal turn from the first of them would move them. (One
/// frame so is a move off the map, which the map's fit leaves out, as is a mistyped pulse
/// between two frames that did move; a step lost to backlash where the sweep turns back
/// moves the corners by most of the nominal turn.)
void check_sweep_follows(const Input& input, const std::vector<int>& sweep, int rest, const char* name,
                         const ServoMap& servo, bool pan) {
  const double range_m = mean_range_m(input.frames[std::size_t(rest)]);
  const auto frame_at = [&](std::size_t i) -> const Frame& { return input.frames[std::size_t(sweep[i])]; };
  const auto pulse_at = [&](std::size_t i) { return pan ? frame_at(i).pan_us : frame_at(i).tilt_us; };
  const auto nominal_m = [&](std::size_t i, std::size_t j) {
    return std::abs(servo.angle_rad(pulse_at(j)) - servo.angle_rad(pulse_at(i))) * range_m;
  };
  for (std::size_t first = 0; first + 2 < sweep.size(); ++first) {
    std::size_t last = first;
    double moved_m = 0.0;
    for (std::size_t j = first + 1; j < sweep.size() && frame_at(j).station == frame_at(first).station; ++j) {
      const auto [distance_m, shared] = corner_distance(frame_at(first), frame_at(j));
      if (shared < 3 || !(distance_m < 0.1 * nominal_m(first, j))) break;
      last = j;
      moved_m = std::max(moved_m, distance_m);
    }
    if (last - first < 2) continue;
    std::ostringstream message;
    message << std::fixed << std::setprecision(1) << "the " << name << " servo stopped following its pulses: from "
            << frame_name(frame_at(first)) << " to " << frame_name(frame_at(last)) << " (" << last - first + 1 << " frames, "
            << pulse_at(first) << " to " << pulse_at(last) << " us) the board's corners stay within " << std::setprecision(2)
            << moved_m * 1e3 << std::setprecision(1) << " mm of the first's, where the nominal turn would move them about "
            << nominal_m(first, last) * 1e3
            << " mm; a servo at its mechanical stop, stalled or without power: sweep a range it follows "
               "(frames.csv's pulses, or a live session's limits), or check the servo and its supply";
    throw InputError(message.str());
  }
}

/// Two frames whose pulses differ but whose corners are the same to the last digit: no servo
/// settles so exactly, and no detector repeats itself on another view; the image was repeated.
void check_repeated_frames(const Input& input) {
  for (std::size_t k = 1; k < input.frames.size(); ++k) {
    const Frame& a = input.frames[k - 1];
    const Frame& b = input.frames[k];
    if (a.pan_us == b.pan_us && a.tilt_us == b.tilt_us) continue;
    const auto [distance, shared] = corner_distance(a, b);
    if (shared < 3 || distance != 0.0) continue;
    std::ostringstream message;
    message << frame_name(a) << " and " << frame_name(b) << " have the very same corners, though their pulses differ (pan "
            << a.pan_us << " and " << b.pan_us << " us, tilt " << a.tilt_us << " and " << b.tilt_us
            << " us): the image was repeated (a camera that stopped updating, or corners copied between frames)";
    throw InputError(message.str());
  }
}

/// A station seen only away from rest fixes the pan map's shape over its pulses but not its
/// angle there (its board could be turned about the pan axis instead): the fit ties it to the
/// others through the map where their pulses overlap. Every station must reach station 0
/// through stations whose pulse ranges (for this servo) overlap; checked for tilt as well, so
/// that each servo's map is seen continuously.
void check_station_overlap(const Input& input, bool pan) {
  std::map<int, std::pair<double, double>> range;  // station -> (lowest, highest) pulse
  for (const Frame& f : input.frames) {
    const double pulse = pan ? f.pan_us : f.tilt_us;
    const auto [at, inserted] = range.emplace(f.station, std::pair{pulse, pulse});
    if (!inserted) at->second = {std::min(at->second.first, pulse), std::max(at->second.second, pulse)};
  }
  if (range.size() < 2) return;
  // A station that holds this servo at one pulse is tied already: its angle there is the map's
  // at that pulse, with no shape of its own for its board to absorb.
  std::map<int, bool> reached{{0, true}};
  for (const auto& [station, r] : range) reached[station] = reached[station] || r.first == r.second;
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& [station, r] : range) {
      if (reached[station]) continue;
      for (const auto& [other, o] : range) {
        if (reached[other] && std::min(r.second, o.second) > std::max(r.first, o.first)) {
          reached[station] = grew = true;
          break;
        }
      }
    }
  }
  for (const auto& [station, r] : range) {
    if (reached[station]) continue;
    std::ostringstream message;
    message << "station " << station << " sees " << (pan ? "pan" : "tilt") << " pulses " << r.first << ".." << r.second
            << " us, which overlap no station joined to station 0 (";
    bool first = true;
    for (const auto& [other, o] : range) {
      if (!reached[other]) continue;
      message << (first ? "" : ", ") << "station " << other << ": " << o.first << ".." << o.second << " us";
      first = false;
    }
    message << "): its angles cannot be tied to the others; let neighbouring stations share about 10 deg of travel";
    throw InputError(message.str());
  }
}

}  // namespace

SweepSplit split_and_validate(const Input& input) {
  const Checkerboard& board = input.rig.board;
  if (board.cols < 3 || board.rows < 3 || !(board.square_m > 0.0)) {
    throw InputError("the board must have at least 3 x 3 inner corners and a positive square size");
  }
  const std::size_t all = std::size_t(board.corner_count());
  const SweepSplit sweeps = split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us());
  std::vector<bool> moved(input.frames.size(), false);
  for (const std::vector<int>* sweep : {&sweeps.pan, &sweeps.tilt, &sweeps.mixed}) {
    for (const int k : *sweep) moved[std::size_t(k)] = true;
  }
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    for (const CornerMeasurement& c : f.corners) {
      if (!c.camera_m.allFinite()) throw InputError(frame_name(f) + ": corner (" + std::to_string(c.row) + ", " + std::to_string(c.col) + ") is not finite");
      if (!c.covariance_m2.isZero() &&
          (!c.covariance_m2.allFinite() || Eigen::LLT<Eigen::Matrix3d>(c.covariance_m2).info() != Eigen::Success)) {
        throw InputError(frame_name(f) + ": corner (" + std::to_string(c.row) + ", " + std::to_string(c.col) +
                         ")'s covariance is not positive definite");
      }
      if (!c.pixel_covariance_px2.isZero() && (!c.pixel_covariance_px2.allFinite() ||
                                               Eigen::LLT<Eigen::Matrix2d>(c.pixel_covariance_px2).info() != Eigen::Success)) {
        throw InputError(frame_name(f) + ": corner (" + std::to_string(c.row) + ", " + std::to_string(c.col) +
                         ")'s pixel covariance is not positive definite");
      }
      if (!board.contains(c.row, c.col)) {
        throw InputError(frame_name(f) + ": corner (" + std::to_string(c.row) + ", " + std::to_string(c.col) + ") is off the board");
      }
    }
    // The rest frame is checked below; a later return to rest adds nothing the sweeps do not.
    if (moved[k] && f.corners.size() * 2 < all) {
      std::ostringstream message;
      message << frame_name(f) << ": " << f.corners.size() << " of " << all
              << " corners; at least half are needed (drop the frame or fix the detection)";
      throw InputError(message.str());
    }
  }
  if (sweeps.rest < 0) {
    throw InputError("no frame has both rest pulses: the rest pose defines the world frame, so a sweep needs one");
  }
  const Frame& rest = input.frames[std::size_t(sweeps.rest)];
  if (rest.corners.size() != all) {
    std::ostringstream message;
    message << frame_name(rest) << " (the rest frame): " << rest.corners.size() << " of " << all
            << " corners; the rest frame defines the board in the world and needs every corner";
    throw InputError(message.str());
  }
  // The rest frame's station starts the fit (its sweeps' measured turns): they must do.
  const auto at_rest_station = [&](const std::vector<int>& frames) {
    std::vector<int> kept;
    for (const int k : frames) {
      if (input.frames[std::size_t(k)].station == 0) kept.push_back(k);
    }
    return kept;
  };
  check_sweep(input, at_rest_station(sweeps.pan), "pan", input.rig.pan_servo, true);
  check_sweep(input, at_rest_station(sweeps.tilt), "tilt", input.rig.tilt_servo, false);
  check_sweep_moves(input, at_rest_station(sweeps.pan), sweeps.rest, "pan", input.rig.pan_servo, true);
  check_sweep_moves(input, at_rest_station(sweeps.tilt), sweeps.rest, "tilt", input.rig.tilt_servo, false);
  check_sweep_follows(input, at_rest_station(sweeps.pan), sweeps.rest, "pan", input.rig.pan_servo, true);
  check_sweep_follows(input, at_rest_station(sweeps.tilt), sweeps.rest, "tilt", input.rig.tilt_servo, false);
  check_repeated_frames(input);

  if (rest.station != 0) {
    throw InputError(frame_name(rest) + " (the rest frame) is at station " + std::to_string(rest.station) +
                     "; the rest frame defines the world and its board is station 0");
  }
  check_station_overlap(input, true);
  check_station_overlap(input, false);

  std::map<int, BoardAxes> first_axes{{0, board_axes(rest)}};  // each station's reference
  for (const Frame& f : input.frames) {
    const BoardAxes axes = board_axes(f);
    const BoardAxes& rest_axes = first_axes.emplace(f.station, axes).first->second;
    if (std::abs(axes.median_spacing_m - input.rig.board.square_m) > 0.2 * input.rig.board.square_m) {
      std::ostringstream message;
      message << frame_name(f) << ": neighbouring corners are " << axes.median_spacing_m * 1e3
              << " mm apart (median), but the board's squares are " << input.rig.board.square_m * 1e3
              << " mm: these points are not the board (wrong square size, units, or corners)";
      throw InputError(message.str());
    }
    if (axes.along_cols.dot(rest_axes.along_cols) < 0.0 || axes.along_rows.dot(rest_axes.along_rows) < 0.0) {
      const std::string reference =
          f.station == 0 ? std::string("the rest frame") : "station " + std::to_string(f.station) + "'s first frame";
      // In the image the corners run as the reference's: their 3D positions are wrong, not their
      // numbering (a pose PnP turned over, as intrinsics far off make it).
      if (axes.has_pixels && rest_axes.has_pixels && axes.along_cols_px.dot(rest_axes.along_cols_px) > 0.0 &&
          axes.along_rows_px.dot(rest_axes.along_rows_px) > 0.0) {
        throw InputError(frame_name(f) + ": its corners run the same way as " + reference +
                         "'s in the image, but their 3D positions turn the board over against it: the 3D corners are "
                         "wrong, not their order (placed by PnP, the camera's intrinsics are far off: check fx, fy, cx, "
                         "cy and the distortion in rig.yaml or the camera file; from depth, the depth images)");
      }
      throw InputError(frame_name(f) + ": the corner order is flipped against " + reference +
                       " (its rows or columns run the other way); every frame must number the corners the same way");
    }
  }
  return sweeps;
}

}  // namespace pantilt::calib::detail
