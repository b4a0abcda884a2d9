/// @file targeting.hpp
/// The paper's targeting experiment (its section 4.2) on a synthetic rig with known truth, and
/// the methods it compares. For each target (the board's corners as measured at the rest
/// pose), a method's model gives the aim; the pulses, rounded to the firmware's 0.5 us step,
/// move the scenario's *true* rig (its true servo gains, backlash, deadband and jitter); the
/// camera then observes the board, and the target's landing is measured twice: the pixel where
/// its corner is detected against the requested pixel (px), and its 3D position in the new
/// camera frame (from depth, or PnP on an RGB-only rig) against the point the aim predicted,
/// range times the ray (mm).
///
/// Methods (docs/benchmarks.md has their numbers):
///  - ideal: the SPCM-style baseline (Li et al. 2015): axes through the optical centre along
///    camera y and x, the servos' datasheet gain, the closed-form aim;
///  - paper: the paper's own pipeline: the `linear` estimator (angles as commanded with the
///    datasheet gain; station 0's frames, the one placement it fits) and its Algorithm 1
///    (Jacobian-transpose) aim;
///  - pantilt: the `refined` estimator (axes, servo maps with their backlash and curves, and
///    corners together) and Newton, each pose reached from below (servo_map.hpp);
///  - pantilt-line: the same with every servo map held straight (calib::Options::servo_curves
///    off): what the curves are worth (not in the default set);
///  - oracle: the true axes and servo maps (gain, backlash) with Newton, reached the same way:
///    what a perfect calibration would give with the same servos (their deadband and jitter
///    remain).
///
/// Measurement is at the fast level (scenario.hpp: detection noise on the corner pixels, depth
/// noise on the 3D), not from rendered images.
///
/// Target sets (TargetSet): the paper's (the board's corners at rest), or points over the
/// swept range or over the whole working range, measured as a lone point is (sim::observe_point).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::eval {

enum class Method { ideal, paper, pantilt_line, pantilt, oracle };
const char* to_string(Method method);
Method method_from_string(const std::string& name);  ///< throws InputError
/// ideal, paper, pantilt, oracle: the default set, in the order of every table and chart.
std::vector<Method> all_methods();

/// What the rig is aimed at:
///  - board: the rest frame's measured corners (the paper's targets);
///  - wide: points over the swept range: true pan and tilt uniform over the angles the sweep's
///    commanded pulses reach on the true maps (every station's), range uniform over 0.6 to
///    2.25 times the board's distance at rest, each on the optical axis at its pose;
///  - full: the same over the whole working range: 0.61 of each joint's travel from rest to
///    its limits (the paper's rig: pan +-55 deg, tilt +-27 deg; 1.2 to 4.5 m).
enum class TargetSet { board, wide, full };
const char* to_string(TargetSet set);
TargetSet target_set_from_string(const std::string& name);  ///< throws InputError
/// The number of targets of the wide and full sets.
inline constexpr int kRangeTargets = 60;

/// One target's outcome.
struct TargetOutcome {
  int target = 0;  ///< the corner's index, row * cols + col
  AimStatus status = AimStatus::no_convergence;
  double pan_us = 0.0;  ///< commanded, on the firmware's step (when status is ok)
  double tilt_us = 0.0;
  Eigen::Vector2d pixel_error_px = Eigen::Vector2d::Zero();  ///< detected corner - requested pixel
  Eigen::Vector3d error_m = Eigen::Vector3d::Zero();         ///< measured target - predicted point
  /// The aim's predicted 1-sigma error (AimResult::predicted_error), when the method has an
  /// uncertainty; and the observed error across the requested ray, to compare with it.
  std::optional<PointingError> predicted;
  double across_mm = 0.0;
};

/// The paper's figures of merit over the targets that were aimed (status ok): RMSE of the L2
/// norms, and the mean absolute error of each component.
struct Metrics {
  int targets = 0;  ///< aimed and measured
  int failed = 0;   ///< targets whose aim did not succeed (not commanded)
  double rmse_px = 0.0;
  double mae_x_px = 0.0;
  double mae_y_px = 0.0;
  double rmse_mm = 0.0;
  double mae_x_mm = 0.0;
  double mae_y_mm = 0.0;
  double mae_z_mm = 0.0;
  /// The RMS of the observed error across the ray (mm), and of the predicted 1-sigma errors
  /// (mm, px; 0 without predictions): observed RMS over predicted RMS is within 0.7-1.3 when
  /// the predictions are honest (docs/aiming.md, "Predicted error").
  double across_rmse_mm = 0.0;
  double predicted_mm = 0.0;
  double predicted_px = 0.0;
};
Metrics metrics_of(const std::vector<TargetOutcome>& outcomes);

struct TargetingOptions {
  AimSolver solver = AimSolver::newton;
  /// The pixel that should land on each target; the principal point (optical axis) if empty.
  std::optional<Eigen::Vector2d> pixel;
  /// Target i is the board's corner i, measured as the camera detects it; off, the targets are
  /// points, each measured by sim::observe_point.
  bool board_corners = true;
  /// When given, each aim predicts its error (TargetOutcome::predicted).
  std::optional<ModelUncertainty> uncertainty;
};

/// Aims the scenario's true rig, from power-on (servo randomness from kTargetingServoStream),
/// at each target in turn with `model`; target i is the board's corner i, in the world frame,
/// or a point (TargetingOptions::board_corners).
/// Each aim starts from the pose the previous one commanded; a model with backlash (pantilt,
/// oracle) arrives at each pose from below, after a take-up move when needed.
std::vector<TargetOutcome> run_targeting(const sim::Scenario& scenario, const PanTiltModel& model,
                                         const std::vector<Eigen::Vector3d>& targets_world_m,
                                         const TargetingOptions& options = {});

/// The targets: the rest frame's measured corners (world = rest camera frame), row-major;
/// throws InputError unless the rest frame has every corner.
std::vector<Eigen::Vector3d> rest_targets(const calib::Input& input);

/// The targets of `set` (TargetSet) for the scenario whose sweep gave `input` (the swept range
/// is the input's commanded pulses on the true maps), random from the scenario's seed.
std::vector<Eigen::Vector3d> targets_of(TargetSet set, const sim::Scenario& scenario, const calib::Input& input);

/// The model a method aims with, from the sweep's input (calibrating when the method does),
/// and the solver it aims with.
struct MethodModel {
  PanTiltModel model;
  AimSolver solver = AimSolver::newton;
  /// pantilt's methods: the calibration's uncertainty, so each aim predicts its error.
  std::optional<ModelUncertainty> uncertainty;
};
/// `fit`: the options pantilt's methods calibrate with (their curves are each method's own;
/// their method refined on the 3D corners, or with `fit.intrinsics` refine, the camera to be
/// fitted with the rig, the bundle fit of the corners' pixels as pt_calibrate's).
MethodModel method_model(Method method, const sim::Scenario& scenario, const calib::Input& input,
                         const calib::Options& fit = {});

/// The experiment over several seeds of one preset.
struct ExperimentOptions {
  std::vector<Method> methods = all_methods();
  std::vector<std::uint64_t> seeds = {1, 2, 3, 4, 5};
  TargetSet targets = TargetSet::board;
  /// Board stations of the presets' sweeps (sim::Scenario::stations); empty: the preset's own.
  /// A dataset has its own.
  std::optional<int> stations;
  /// Further stations turned about tilt (sim::Scenario::tilt_stations); empty: the preset's.
  std::optional<int> tilt_stations;
  /// The presets' true servo maps: their own bend, straight or S-shaped (sim::with_servo_shape).
  sim::ServoShape servo_shape = sim::ServoShape::preset;
  std::optional<Eigen::Vector2d> pixel;
  /// The options pantilt's methods calibrate with (their method and curves are each method's).
  calib::Options fit;
  unsigned threads = 0;  ///< seeds in parallel; 0: one per core
  std::function<void(int, int)> progress;  ///< (seeds done, seeds)
};

struct MethodRun {
  Method method = Method::pantilt;
  std::uint64_t seed = 0;
  Metrics metrics;
};

/// Mean and sample standard deviation over the seeds of each figure of merit.
struct MethodSummary {
  Method method = Method::pantilt;
  int seeds = 0;
  Metrics mean;
  Metrics spread;  ///< standard deviation (0 with one seed); its counts are unused
  int failed = 0;  ///< targets that failed, summed over the seeds
};

struct Experiment {
  std::string preset;
  bool has_depth = true;
  int targets = 0;  ///< per run
  TargetSet target_set = TargetSet::board;
  int stations = 1;  ///< of the sweep the methods calibrated from (both kinds)
  sim::ServoShape servo_shape = sim::ServoShape::preset;
  std::vector<MethodRun> runs;          ///< seed-major, methods in the options' order
  std::vector<MethodSummary> summary;   ///< per method, in the options' order
};

/// Runs the targeting experiment for every method and seed; throws InputError for an unknown
/// preset or no methods or seeds.
Experiment run_experiment(const std::string& preset, const ExperimentOptions& options = {});

/// The experiment on a dataset with truth.yaml (pt_sim's, or a live session's with a sim:
/// camera): every method calibrates from the dataset itself (the corners found in its images
/// as pt_calibrate finds them, or its corners.csv), and the rig read back from truth.yaml
/// (render/truth.hpp: read_truth) is aimed. `options.seeds` vary only the targeting's servo and
/// sensor draws. `experiment.preset` is the dataset's path.
Experiment run_experiment_on_dataset(const std::filesystem::path& dataset, const ExperimentOptions& options = {});

/// How honest a method's predicted errors were (Metrics::predicted_mm): per run, the observed
/// RMS over the predicted RMS, across the ray (mm) and in the image (px); mean and sd over the
/// runs. Empty when the method predicted none.
struct PredictionCheck {
  int seeds = 0;
  double observed_mm = 0.0, predicted_mm = 0.0;  ///< means over the runs of their RMS
  double observed_px = 0.0, predicted_px = 0.0;
  double mm_mean = 0.0, mm_sd = 0.0;
  double px_mean = 0.0, px_sd = 0.0;
};
std::optional<PredictionCheck> prediction_check(const Experiment& experiment, Method method);

/// The summary as a Markdown table (mean +- sd over the seeds), with ratio columns of each
/// method's RMSE in mm against pantilt's and the oracle's (when they were run).
std::string format_markdown(const Experiment& experiment);
/// Every run as CSV: preset,method,seed,targets,failed,rmse_px,...,mae_z_mm.
std::string format_csv(const Experiment& experiment);

}  // namespace pantilt::eval
