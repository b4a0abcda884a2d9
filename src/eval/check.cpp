// check_aim(): the targeting experiment on a live rig, measured by its own camera (check.hpp).
#include "pantilt/eval/check.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/vision/board_detection.hpp"
#include "pantilt/vision/corner_order.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::eval {
namespace {

/// A frame's corners in the rest frame's canonical order: pixels, and 3D (NaN where unknown).
struct SeenCorners {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points_m;
};

Eigen::Vector3d known_or_nan(const std::optional<Eigen::Vector3d>& point) {
  return point.value_or(Eigen::Vector3d::Constant(std::nan("")));
}

/// The grabbed frame's board, ordered as `reference` (the corners' predicted pixels at this
/// pose) orders it, or (no reference) as the rest frame is; empty with `why` when not found.
std::optional<SeenCorners> seen_corners(const capture::CapturedFrame& frame, const io::DatasetRig& rig,
                                        const std::vector<Eigen::Vector2d>* reference, std::string& why) {
  const vision::ImageCorners found = vision::image_corners(frame.color, frame.depth, rig);
  if (!found.found()) {
    why = found.failure;
    return std::nullopt;
  }
  const int cols = rig.board.cols;
  const int rows = rig.board.rows;
  std::vector<int> order;
  if (reference == nullptr) {
    order = vision::order_rest_frame(found.detection.pixels, cols, rows);
  } else {
    const vision::OrderMatch match = vision::order_like(found.detection.pixels, *reference, cols, rows);
    if (!match.decided) {
      char text[200];
      std::snprintf(text, sizeof text,
                    "the board's corners match no order clearly (%.1f px from the predicted ones, the next order %.1f px)",
                    match.best_px, match.second_px);
      why = text;
      return std::nullopt;
    }
    order = match.map;
  }
  SeenCorners seen;
  seen.pixels = vision::reorder(found.detection.pixels, order);
  std::vector<Eigen::Vector3d> points;
  for (const std::optional<Eigen::Vector3d>& p : found.points) points.push_back(known_or_nan(p));
  seen.points_m = vision::reorder(points, order);
  return seen;
}

/// The targets' row-major indices: every corner, or `max_targets` spread evenly over them.
std::vector<int> chosen_targets(int corners, int max_targets) {
  std::vector<int> chosen;
  const int n = max_targets > 0 && max_targets < corners ? max_targets : corners;
  for (int k = 0; k < n; ++k) chosen.push_back(int(std::floor((double(k) + 0.5) * corners / n)));
  return chosen;
}

std::string pulses_text(double pan_us, double tilt_us) {
  char text[64];
  std::snprintf(text, sizeof text, "pan %.1f us, tilt %.1f us", pan_us, tilt_us);
  return text;
}

/// What the landings say about the rig beyond their errors: a servo that does not move (dead,
/// unpowered, stalled; a wire off mid-check) or a calibration of another rig shows as corners
/// that moved a different distance than the aims asked. Each measured target's asked image
/// motion from the rest pose is split by servo (pan alone to its aim, then tilt) and the motion
/// seen is fitted as s_pan x the pan's part + s_tilt x the tilt's: a working rig has both scales
/// 1 within the errors over the motion (~1 px in hundreds: 0.01), a dead servo 0. Targets that
/// missed by more than a quarter of their motion (and 10 px) are named too: a servo that died
/// late moves the scales little.
std::vector<std::string> motion_warnings(const PanTiltModel& model, const std::vector<Eigen::Vector3d>& targets,
                                         const JointAngles& rest, const CheckResult& result) {
  std::vector<std::string> warnings;
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d moment = Eigen::Vector2d::Zero();
  int n = 0, missed = 0;
  std::string first_missed;
  char text[320];
  for (const TargetOutcome& o : result.outcomes) {
    if (o.status != AimStatus::ok) continue;
    const Eigen::Vector3d& target = targets[std::size_t(o.target)];
    const JointAngles at = model.angles_from_below(o.pan_us, o.tilt_us);
    const Eigen::Vector2d from = model.camera.project(model.camera_from_world(target, rest.pan_rad, rest.tilt_rad));
    const Eigen::Vector2d pan_moved = model.camera.project(model.camera_from_world(target, at.pan_rad, rest.tilt_rad));
    Eigen::Matrix<double, 2, 2> parts;
    parts.col(0) = pan_moved - from;
    parts.col(1) = result.pixel_px - pan_moved;
    const Eigen::Vector2d seen = result.pixel_px + o.pixel_error_px - from;
    normal += parts.transpose() * parts;
    moment += parts.transpose() * seen;
    ++n;
    const double asked = (result.pixel_px - from).norm();
    if (o.pixel_error_px.norm() > std::max(10.0, 0.25 * asked)) {
      if (missed++ == 0) {
        std::snprintf(text, sizeof text, "target %d (row %d, col %d) landed %.0f px off after a move of %.0f px", o.target,
                      o.target / result.board_cols, o.target % result.board_cols, o.pixel_error_px.norm(), asked);
        first_missed = text;
      }
    }
  }
  if (missed > 0) {
    std::snprintf(text, sizeof text,
                  "%d of %d targets missed by more than a quarter of the move that aimed them (first: %s): a servo "
                  "stopped moving, the board was moved, or the calibration is not this rig's",
                  missed, n, first_missed.c_str());
    warnings.emplace_back(text);
  }
  const char* names[2] = {"pan", "tilt"};
  for (int axis = 0; axis < 2; ++axis) {
    // A scale is observed when the targets asked that servo for some motion: 5 px rms at least.
    if (n == 0 || normal(axis, axis) < 25.0 * n || std::abs(normal.determinant()) < 1e-9 * normal.squaredNorm()) continue;
    const Eigen::Vector2d scale = normal.ldlt().solve(moment);
    if (std::abs(scale[axis] - 1.0) > 0.1) {
      std::snprintf(text, sizeof text,
                    "the corners moved %.2f x as far as the aims asked of the %s servo (1 expected, over %d targets): "
                    "%s",
                    scale[axis], names[axis], n,
                    scale[axis] < 0.5 ? "is it moving (powered, attached, not stalled)?"
                                      : "is the calibration this rig's (its servos, lens, mounting)?");
      warnings.emplace_back(text);
    }
  }
  return warnings;
}

}  // namespace

CheckResult check_aim(device::ServoLink& link, capture::Camera& camera, const PanTiltModel& calibrated,
                      const io::DatasetRig& given_rig, const CheckOptions& options) {
  if (!(options.settle_s >= 0.0)) throw InputError("check: the settle time must be at least 0 s");
  if (!(options.move_timeout_s > 0.0)) throw InputError("check: the move timeout must be positive");
  const PanTiltModel model = device::within_board_limits(calibrated, link.limits());
  io::DatasetRig rig = given_rig;
  rig.camera = model.camera;  // the 3D (depth's rays, PnP) as the calibration sees it
  const auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  const auto move_and_look = [&](double pan_us, double tilt_us) {
    if (options.cancelled && options.cancelled()) throw Cancelled("the check was stopped");
    capture::move_and_settle(link, camera, model, pan_us, tilt_us, options.settle_s, options.move_timeout_s);
    return camera.grab();
  };

  CheckResult result;
  result.has_depth = camera.has_depth();
  result.board_cols = rig.board.cols;
  result.pixel_px = options.pixel.value_or(model.camera.principal_point());
  const Eigen::Vector3d ray = model.camera.ray(result.pixel_px);

  // The targets: the board's corners in the rest frame (the world frame).
  double pan_us = model.pan_servo.rest_us();
  double tilt_us = model.tilt_servo.rest_us();
  // The rest pose is reached from below, as every aim's is: with backlash it settles short of
  // angle zero (the power-on pose, the world frame), where the model says it lands. Each arrival
  // settles elsewhere in the deadband, an error every target measured there would share: the
  // targets are the mean over several arrivals.
  const JointAngles rest_angles = model.angles_from_below(pan_us, tilt_us);
  std::string why;
  std::vector<Eigen::Vector3d> sum;
  std::vector<int> looks;
  std::vector<Eigen::Vector2d> rest_pixels;
  for (int look = 0; look < std::max(options.rest_looks, 1); ++look) {
    const capture::CapturedFrame rest_frame = move_and_look(pan_us, tilt_us);
    if (result.has_depth && rest_frame.depth.empty()) {
      throw InputError(camera.description() + ": the camera has depth but its frame at rest came without it");
    }
    // The first look fixes the corners' order, the later ones follow it.
    const std::optional<SeenCorners> rest = seen_corners(rest_frame, rig, look == 0 ? nullptr : &rest_pixels, why);
    if (!rest) {
      // A board of another size than the rig's says so (the first look: later ones follow its order).
      const std::string advice = look == 0 ? "; " + vision::board_size_advice(rest_frame.color, rig.board.cols, rig.board.rows) : "";
      throw InputError("the check needs the whole board in view at rest (" + pulses_text(pan_us, tilt_us) +
                       "): " + why + "; place it where the calibration's rest frame saw it" + advice);
    }
    if (look == 0) {
      sum.assign(rest->points_m.size(), Eigen::Vector3d::Zero());
      looks.assign(rest->points_m.size(), 0);
      rest_pixels = rest->pixels;
    }
    for (std::size_t i = 0; i < sum.size(); ++i) {
      if (!rest->points_m[i].allFinite()) continue;
      sum[i] += model.world_from_camera(rest->points_m[i], rest_angles.pan_rad, rest_angles.tilt_rad);
      ++looks[i];
    }
  }
  std::vector<Eigen::Vector3d> targets;
  for (std::size_t i = 0; i < sum.size(); ++i) {
    targets.push_back(looks[i] > 0 ? Eigen::Vector3d(sum[i] / looks[i]) : Eigen::Vector3d::Constant(std::nan("")));
  }
  log("the board at rest: " + std::to_string(targets.size()) + " corners, the targets (the mean of " +
      std::to_string(std::max(options.rest_looks, 1)) + " looks)");

  AimOptions aim_options;
  aim_options.solver = options.solver;
  aim_options.pixel = options.pixel;
  const std::vector<int> chosen = chosen_targets(int(targets.size()), options.max_targets);
  // Open loop: one look at the aimed pose; closed: looks until the corner is on the pixel.
  capture::ClosedLoopOptions loop = options.closed_loop.value_or(capture::ClosedLoopOptions{0.0, 1});
  loop.settle_s = options.settle_s;
  loop.move_timeout_s = options.move_timeout_s;
  int done = 0;
  for (const int i : chosen) {
    if (options.cancelled && options.cancelled()) throw Cancelled("the check was stopped");
    ++done;
    char name[64];
    std::snprintf(name, sizeof name, "target %d/%zu (row %d, col %d)", done, chosen.size(), i / rig.board.cols,
                  i % rig.board.cols);
    if (!targets[std::size_t(i)].allFinite()) {
      result.unseen.push_back({i, "no depth at the corner in the rest frame"});
      log(std::string(name) + ": not aimed: " + result.unseen.back().reason);
      continue;
    }
    TargetOutcome outcome;
    outcome.target = i;
    aim_options.from = model.angles_from_pulses(pan_us, tilt_us);
    // The board seen in each look's frame, ordered by where the calibration puts its corners at
    // the pulses (arriving from below); the aimed corner's pixel is the target's.
    std::optional<SeenCorners> seen;
    const capture::TargetFinder find_corner = [&](const capture::CapturedFrame& frame, double at_pan_us, double at_tilt_us) {
      const JointAngles at = model.angles_from_below(at_pan_us, at_tilt_us);
      std::vector<Eigen::Vector2d> predicted;
      for (const Eigen::Vector3d& t : targets) {
        predicted.push_back(t.allFinite() ? model.camera.project(model.camera_from_world(t, at.pan_rad, at.tilt_rad))
                                          : Eigen::Vector2d::Zero());
      }
      seen = seen_corners(frame, rig, &predicted, why);
      return seen ? std::optional<Eigen::Vector2d>(seen->pixels[std::size_t(i)]) : std::nullopt;
    };
    const capture::ClosedLoopAim aimed =
        capture::aim_closed_loop(link, camera, model, targets[std::size_t(i)], find_corner, aim_options, loop);
    outcome.status = aimed.open_loop.status;
    if (aimed.open_loop.status != AimStatus::ok) {
      log(std::string(name) + ": cannot aim (" + to_string(aimed.open_loop.status) + "): " + aimed.open_loop.message);
      result.outcomes.push_back(outcome);
      continue;
    }
    pan_us = outcome.pan_us = aimed.looks.back().pan_us;
    tilt_us = outcome.tilt_us = aimed.looks.back().tilt_us;
    if (!seen || !seen->points_m[std::size_t(i)].allFinite()) {
      result.unseen.push_back({i, seen ? "no depth at the corner" : why});
      log(std::string(name) + ": " + pulses_text(pan_us, tilt_us) + ": not measured: " + result.unseen.back().reason);
      continue;
    }
    outcome.pixel_error_px = seen->pixels[std::size_t(i)] - result.pixel_px;
    outcome.error_m = seen->points_m[std::size_t(i)] - aimed.open_loop.range_m * ray;
    char line[200];
    std::snprintf(line, sizeof line, ": %s: landed %.2f px, %.2f mm off", pulses_text(pan_us, tilt_us).c_str(),
                  outcome.pixel_error_px.norm(), outcome.error_m.norm() * 1e3);
    std::string text = name + std::string(line);
    if (options.closed_loop) text += " (" + std::to_string(aimed.looks.size()) + " looks: " + aimed.stopped + ")";
    log(text);
    result.outcomes.push_back(outcome);
    result.looks.push_back(int(aimed.looks.size()));
    result.looks_s.push_back(aimed.elapsed_s);
  }
  link.move(model.pan_servo.rest_us(), model.tilt_servo.rest_us());
  link.wait_until_settled(options.move_timeout_s);
  result.metrics = metrics_of(result.outcomes);
  result.warnings = motion_warnings(model, targets, rest_angles, result);
  for (const std::string& w : result.warnings) log("warning: " + w);
  return result;
}

Experiment CheckResult::experiment(const std::string& name) const {
  Experiment e;
  e.preset = name;
  e.has_depth = has_depth;
  e.targets = metrics.targets + metrics.failed + int(unseen.size());
  e.target_set = TargetSet::board;
  MethodRun run;
  run.method = Method::pantilt;
  run.metrics = metrics;
  e.runs.push_back(run);
  MethodSummary summary;
  summary.method = Method::pantilt;
  summary.seeds = 1;
  summary.mean = metrics;
  summary.failed = metrics.failed;
  e.summary.push_back(summary);
  return e;
}

std::string format_check_csv(const CheckResult& result) {
  std::ostringstream out;
  out << "target,row,col,status,pan_us,tilt_us,error_x_px,error_y_px,error_x_mm,error_y_mm,error_z_mm\n";
  const int cols = result.board_cols;
  char line[256];
  for (const TargetOutcome& o : result.outcomes) {
    if (o.status != AimStatus::ok) {
      std::snprintf(line, sizeof line, "%d,%d,%d,%s,,,,,,,\n", o.target, o.target / cols, o.target % cols, to_string(o.status));
    } else {
      std::snprintf(line, sizeof line, "%d,%d,%d,ok,%.1f,%.1f,%.4f,%.4f,%.4f,%.4f,%.4f\n", o.target, o.target / cols,
                    o.target % cols, o.pan_us, o.tilt_us, o.pixel_error_px.x(), o.pixel_error_px.y(), o.error_m.x() * 1e3,
                    o.error_m.y() * 1e3, o.error_m.z() * 1e3);
    }
    out << line;
  }
  for (const UnseenTarget& u : result.unseen) {
    // The reason in quotes (it holds commas), its own quotes doubled.
    std::string reason;
    for (const char c : u.reason) reason += c == '"' ? std::string("\"\"") : std::string(1, c);
    out << u.target << "," << u.target / cols << "," << u.target % cols << ",\"unseen: " << reason << "\",,,,,,,\n";
  }
  return out.str();
}

}  // namespace pantilt::eval
