/// @file session.hpp
/// A live calibration session: the rig sweeps itself through the calibration poses
/// (core/sweep_plan.hpp: rest, pan end to end, tilt end to end, each sweep's later poses
/// reached from below, then the diagonal poses toward the image's corners) with a settle time after each move, a frame is captured at each pose,
/// and the dataset is written as it goes (rig.yaml first, then each frame's images and
/// frames.csv rewritten atomically, and a synthetic camera's truth.yaml), so a session that
/// stops part-way leaves a dataset of the frames so far, and a finished one can be calibrated
/// again offline.
///
/// The board must be found at the rest pose before the sweep starts. Sweep ranges not given
/// are chosen from that rest frame: the board's outline (one and a half squares beyond its
/// outer corners) and the image's edges give the angle each joint can turn either way with
/// the whole board in view, as an ideal rig would; a fraction of it, through the nominal gain,
/// within the board's pulse limits, is the range (a skewed or offset rig may lose the board at
/// the ends: those frames are skipped by the calibration, with a warning).
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "pantilt/capture/camera.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::capture {

/// What a session does with a --save-dataset directory that holds a dataset already.
enum class ExistingDataset {
  refuse,     ///< FileError: only a new or empty directory is written
  overwrite,  ///< its dataset files (rig.yaml, frames.csv, corners.csv, truth.yaml, color/ and
              ///< depth/ frame images) are removed first; a directory holding anything else is refused
  resume,     ///< continues an interrupted session: the saved frames are kept where they are the
              ///< poses this session plans (the same options), the rest captured (see run_session)
};

struct SessionOptions {
  /// Pulse ranges (frames are set from pan_frames/tilt_frames); empty: from the rest frame.
  std::optional<std::pair<double, double>> pan_range_us;
  std::optional<std::pair<double, double>> tilt_range_us;
  int pan_frames = 25;
  int tilt_frames = 11;
  /// Diagonal poses after the cross (core/sweep_plan.hpp), so that the board visits the
  /// image's corners and the lens distortion is seen where it is largest.
  MixedPoses mixed{8, 0.85};
  /// Time after the board reports a move settled before the frame is taken (the servo's
  /// mechanics lag the pulse), s.
  double settle_s = 0.5;
  /// A move that has not settled by then is an error, s.
  double move_timeout_s = 10.0;
  /// The automatic range's share of the turn an ideal rig could make with the board in view.
  double auto_range_fraction = 0.85;
  /// Board stations: 1, the board where the rest frame sees it; each further one is asked for
  /// (place_board), found by turning pan outward from the furthest pulse seen so far on its
  /// side (odd stations right, larger pulses; even ones left) and swept as the first, about
  /// its own pan pulse (no diagonal poses).
  int stations = 1;
  /// Board placements after the stations, each asked for in turn from standard_placements()
  /// (core/sweep_plan.hpp: nearer, then turned one way and the other) and swept as station 0
  /// is, from rest, its ranges from its own rest frame. What a camera calibrated from the
  /// sweep needs to tell its focal length from the board's distance. 0..3.
  int placements = 0;
  /// Called before each further station with its number and what to do; returns when the
  /// board is there (pt_calibrate: a prompt and Enter, or at once with --yes). A synthetic
  /// camera then moves its own board (Camera::move_board).
  std::function<void(int station, const std::string& instruction)> place_board;
  /// The search's step, deg of nominal pan.
  double station_search_step_deg = 4.0;
  /// Progress lines ("frame 3/37: pan 1412.5 us, tilt 1500 us, board found").
  std::function<void(const std::string&)> log;
  ExistingDataset existing = ExistingDataset::refuse;
  /// Asked before each move: true stops the session with pantilt::Cancelled, whose message
  /// says how many frames the dataset keeps (pt_calibrate: Ctrl-C).
  std::function<bool()> cancelled;
};

struct SessionResult {
  SweepRange pan;
  SweepRange tilt;
  /// Each further station's pan range (its tilt range is station 0's).
  std::vector<SweepRange> station_pan;
  /// Each placement's pan and tilt ranges.
  std::vector<std::pair<SweepRange, SweepRange>> placement_ranges;
  int frames = 0;
  int frames_with_board = 0;  ///< as found during the session (the calibration finds them again)
  int kept = 0;               ///< resume: the frames kept from the interrupted session (counted in `frames`)
};

/// Throws InputError for options no session can run (counts out of bounds: --pan-frames and
/// --tilt-frames 3..1000, --mixed-frames 0..1000, --stations 1..9, ...), FileError for a
/// `dataset` that exists and is not an empty directory (ExistingDataset::refuse), that holds
/// files no dataset has (overwrite), or that holds no readable session dataset (resume, unless
/// empty). run_session checks them first; a tool checks them before it opens the board
/// (opening resets it).
void check_session(const std::filesystem::path& dataset, const SessionOptions& options);

/// Runs the session into `dataset` (created; it must not exist or be empty, unless
/// options.existing says otherwise). Resuming, the session plans as the interrupted one did
/// (the rest frames' board found again in their saved images) and keeps each saved frame whose
/// pose is the plan's (an InputError when one is not: other options, or another rig.yaml);
/// a board station whose sweep is complete is not asked for again; the station in progress
/// is asked for (and searched) again, so the board must be where it was. Throws InputError (no
/// board at rest, a bad range), device::DeviceError (the board), FileError, Cancelled.
SessionResult run_session(device::ServoLink& link, Camera& camera, const io::DatasetRig& rig,
                          const std::filesystem::path& dataset, const SessionOptions& options = {});

/// The automatic sweep range of one joint from the rest frame's board corners (rows of `cols`
/// pixels): rest +- fraction * angle / nominal gain, clamped to [min_us, max_us]. Throws
/// InputError when the board is not wholly inside the image.
SweepRange automatic_range(const io::DatasetRig& rig, const std::vector<Eigen::Vector2d>& rest_corners, bool pan,
                           double fraction, double min_us, double max_us, int frames);

}  // namespace pantilt::capture
