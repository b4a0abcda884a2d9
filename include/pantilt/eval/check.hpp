/// @file check.hpp
/// The paper's targeting experiment (its section 4.2) on the user's own rig, without truth
/// (pt_check, Python's check_aim): the board in view at rest gives the targets (its corners as
/// measured in the rest frame, the world frame), each is aimed at the chosen pixel through the
/// board, the camera looks, and where the corner landed is measured as pt_eval measures it on
/// the synthetic rig (targeting.hpp): the pixel where the camera finds it against the chosen
/// pixel (px), and its 3D position in the new camera frame (from depth, or the board's PnP pose
/// with the calibration's intrinsics) against the point the aim predicted, the range times the
/// pixel's ray (mm). So the figures are pt_eval's, measured by the camera instead of the truth.
///
/// The rest frame is taken arriving from below, as every aim is; with backlash the servos settle
/// short of angle zero (the power-on pose, the world frame), so its corners are put in the
/// world frame at the angles the calibration says that pose lands at, and averaged over several
/// arrivals (CheckOptions::rest_looks).
///
/// Each aim starts from the pose before (the rest pose first) and arrives as the calibration's
/// pulses assume, from below, through a take-up pose when it needs one
/// (device::move_approaching), inside the board's limits (device::within_board_limits). Every
/// wait is on the board's clock. A target whose corner the camera does not find at its pose (the
/// board cut off by the image's edge, no depth there, an order the predicted corners cannot
/// decide) is named and left out of the figures.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/capture/camera.hpp"
#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/eval/targeting.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::eval {

struct CheckOptions {
  /// The pixel each target is put on; the principal point (the optical axis) if empty.
  std::optional<Eigen::Vector2d> pixel;
  AimSolver solver = AimSolver::newton;
  /// After the board reports a move settled, before the frame is taken, s (the session's).
  double settle_s = 0.5;
  /// A move that has not settled by then is a DeviceError, s.
  double move_timeout_s = 10.0;
  /// Arrivals at rest whose corners are averaged into the targets: each settles elsewhere in the
  /// servos' deadband, an error all the targets measured there would share (the check's own,
  /// which pt_eval's power-on rest frame does not have); n looks divide it by sqrt(n).
  int rest_looks = 8;
  /// At most this many targets, spread evenly over the board's corners (row-major); 0: every one.
  int max_targets = 0;
  /// Closed loop (capture/closed_loop.hpp): each target looked at again and corrected until its
  /// corner lies within the tolerance of the pixel; empty: open loop, one look at the aim (the
  /// paper's experiment). Its settle and timeout are the check's.
  std::optional<capture::ClosedLoopOptions> closed_loop;
  /// A line per target ("target 3/70 (row 0, col 2): ... landed 0.42 px, 1.10 mm off").
  std::function<void(const std::string&)> log;
  /// Asked before each move: true stops the check with pantilt::Cancelled.
  std::function<bool()> cancelled;
};

/// A target aimed but not measured, and why.
struct UnseenTarget {
  int target = 0;  ///< the corner's index, row * cols + col
  std::string reason;
};

struct CheckResult {
  /// The targets measured, in the order aimed (TargetOutcome's figures, as pt_eval's), and the
  /// targets whose aim failed (their status; not commanded).
  std::vector<TargetOutcome> outcomes;
  std::vector<UnseenTarget> unseen;
  Metrics metrics;  ///< over `outcomes`
  /// Per measured target (the outcomes with status ok, in order): the frames taken, and the
  /// board's clock from its first move to its last frame, s.
  std::vector<int> looks;
  std::vector<double> looks_s;
  bool has_depth = false;  ///< 3D from depth; else from the board's PnP pose
  Eigen::Vector2d pixel_px = Eigen::Vector2d::Zero();  ///< the pixel aimed at
  int board_cols = 0;                                   ///< for naming a target's row and column
  /// What the landings say is wrong beyond their errors: corners that moved another distance
  /// than the aims asked of a servo (a servo not moving, a calibration of another rig), targets
  /// missed by more than a quarter of their move. Empty on a working rig.
  std::vector<std::string> warnings;
  /// The check as an experiment of one run (method pantilt: the calibration checked; seed 0),
  /// for format_markdown and the Figure-4 chart (chart.hpp). `name` is its title's.
  Experiment experiment(const std::string& name) const;
};

/// Runs the check. `rig`: the board (cols, rows, square) and the depth scale; its camera is
/// replaced by the calibration's (`model.camera`). Throws InputError (no whole board at rest,
/// no depth at its corners), device::DeviceError (the board), Cancelled.
CheckResult check_aim(device::ServoLink& link, capture::Camera& camera, const PanTiltModel& model,
                      const io::DatasetRig& rig, const CheckOptions& options = {});

/// The per-target table as CSV: target,row,col,status,pan_us,tilt_us,error_x_px,error_y_px,
/// error_x_mm,error_y_mm,error_z_mm; unseen targets with their reason and empty figures.
std::string format_check_csv(const CheckResult& result);

}  // namespace pantilt::eval
