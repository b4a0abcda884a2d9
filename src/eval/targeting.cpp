// The targeting experiment: calibrate with each method, aim the true rig at the rest-pose
// corners, measure where they land (see targeting.hpp).
#include "pantilt/eval/targeting.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pantilt/core/detail/nearest_name.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/parallel_for.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"
#include "pantilt/render/measured_corners.hpp"
#include "pantilt/render/truth.hpp"

namespace pantilt::eval {
namespace {

/// Where the frame's corner `i` is measured in 3D: its depth reading, or (RGB only) its
/// place in the board's PnP pose, which needs the whole frame.
Eigen::Vector3d measured_corner(const sim::Scenario& s, const sim::FrameObservation& frame, std::size_t i) {
  return s.sensor.has_depth ? frame.corners[i].camera_m : render::measured_corners(s, frame).camera_m[i];
}

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v;
  return values.empty() ? 0.0 : sum / double(values.size());
}

double standard_deviation(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double m = mean(values);
  double sum = 0.0;
  for (const double v : values) sum += (v - m) * (v - m);
  return std::sqrt(sum / double(values.size() - 1));
}

/// The figures of merit in table order, for summaries and output.
std::vector<double Metrics::*> figures() {
  return {&Metrics::rmse_px,  &Metrics::mae_x_px, &Metrics::mae_y_px, &Metrics::rmse_mm,
          &Metrics::mae_x_mm, &Metrics::mae_y_mm, &Metrics::mae_z_mm};
}

}  // namespace

const char* to_string(Method method) {
  switch (method) {
    case Method::ideal: return "ideal";
    case Method::paper: return "paper";
    case Method::pantilt_line: return "pantilt-line";
    case Method::pantilt: return "pantilt";
    case Method::oracle: return "oracle";
  }
  return "?";
}

Method method_from_string(const std::string& name) {
  for (const Method m : {Method::ideal, Method::paper, Method::pantilt_line, Method::pantilt, Method::oracle}) {
    if (name == to_string(m)) return m;
  }
  throw InputError("unknown method '" + name + "'" +
                   detail::did_you_mean(name, {"ideal", "paper", "pantilt-line", "pantilt", "oracle"}) +
                   ": use ideal, paper, pantilt-line, pantilt or oracle");
}

const char* to_string(TargetSet set) {
  switch (set) {
    case TargetSet::board: return "board";
    case TargetSet::wide: return "wide";
    case TargetSet::full: return "full";
  }
  return "?";
}

TargetSet target_set_from_string(const std::string& name) {
  for (const TargetSet set : {TargetSet::board, TargetSet::wide, TargetSet::full}) {
    if (name == to_string(set)) return set;
  }
  throw InputError("unknown target set '" + name + "'" + detail::did_you_mean(name, {"board", "wide", "full"}) +
                   ": use board, wide or full");
}

std::vector<Method> all_methods() { return {Method::ideal, Method::paper, Method::pantilt, Method::oracle}; }

Metrics metrics_of(const std::vector<TargetOutcome>& outcomes) {
  Metrics m;
  double sum_px2 = 0.0;
  double sum_mm2 = 0.0;
  double sum_across2 = 0.0, sum_predicted_mm2 = 0.0, sum_predicted_px2 = 0.0;
  for (const TargetOutcome& o : outcomes) {
    if (o.status != AimStatus::ok) {
      ++m.failed;
      continue;
    }
    ++m.targets;
    const Eigen::Vector3d error_mm = o.error_m * 1e3;
    sum_px2 += o.pixel_error_px.squaredNorm();
    sum_mm2 += error_mm.squaredNorm();
    m.mae_x_px += std::abs(o.pixel_error_px.x());
    m.mae_y_px += std::abs(o.pixel_error_px.y());
    m.mae_x_mm += std::abs(error_mm.x());
    m.mae_y_mm += std::abs(error_mm.y());
    m.mae_z_mm += std::abs(error_mm.z());
    sum_across2 += o.across_mm * o.across_mm;
    if (o.predicted) {
      sum_predicted_mm2 += o.predicted->sigma_mm * o.predicted->sigma_mm;
      sum_predicted_px2 += o.predicted->sigma_px * o.predicted->sigma_px;
    }
  }
  if (m.targets == 0) return m;
  const double n = double(m.targets);
  m.across_rmse_mm = std::sqrt(sum_across2 / n);
  m.predicted_mm = std::sqrt(sum_predicted_mm2 / n);
  m.predicted_px = std::sqrt(sum_predicted_px2 / n);
  m.rmse_px = std::sqrt(sum_px2 / n);
  m.rmse_mm = std::sqrt(sum_mm2 / n);
  for (double Metrics::*mae : {&Metrics::mae_x_px, &Metrics::mae_y_px, &Metrics::mae_x_mm, &Metrics::mae_y_mm,
                               &Metrics::mae_z_mm}) {
    m.*mae /= n;
  }
  return m;
}

std::vector<TargetOutcome> run_targeting(const sim::Scenario& scenario, const PanTiltModel& model,
                                         const std::vector<Eigen::Vector3d>& targets_world_m,
                                         const TargetingOptions& options) {
  if (options.board_corners && int(targets_world_m.size()) != scenario.board.corner_count()) {
    throw InputError("run_targeting: " + std::to_string(targets_world_m.size()) + " targets for a board of " +
                     std::to_string(scenario.board.corner_count()) + " corners (target i is corner i)");
  }
  sim::SimulatedRig rig(scenario, sim::kTargetingServoStream);
  const Eigen::Vector2d requested = options.pixel.value_or(scenario.truth.camera.principal_point());
  const Eigen::Vector3d ray = model.camera.ray(requested);
  AimOptions aim_options;
  aim_options.solver = options.solver;
  aim_options.pixel = options.pixel;
  aim_options.uncertainty = options.uncertainty;
  double pan_us = model.pan_servo.rest_us();  // power-on: both servos at rest
  double tilt_us = model.tilt_servo.rest_us();
  std::vector<TargetOutcome> outcomes;
  for (std::size_t i = 0; i < targets_world_m.size(); ++i) {
    TargetOutcome outcome;
    outcome.target = int(i);
    aim_options.from = model.angles_from_pulses(pan_us, tilt_us);
    const AimResult aimed = aim(model, targets_world_m[i], aim_options);
    outcome.status = aimed.status;
    outcome.predicted = aimed.predicted_error;
    if (aimed.status == AimStatus::ok) {
      // A model with backlash lands arriving from below: take up the play first when coming
      // from above.
      const PoseApproach approach = pose_approach(model.pan_servo, model.tilt_servo, aimed.pan_us, aimed.tilt_us, pan_us, tilt_us);
      if (approach.needs_take_up()) rig.move_to(approach.take_up_us().first, approach.take_up_us().second);
      pan_us = approach.pan.pulse_us;
      tilt_us = approach.tilt.pulse_us;
      outcome.pan_us = pan_us;
      outcome.tilt_us = tilt_us;
      const JointAngles settled = rig.move_to(pan_us, tilt_us);
      if (options.board_corners) {
        const sim::FrameObservation seen =
            sim::observe_frame(scenario, int(i), pan_us, tilt_us, settled, sim::kTargetingCornerStream);
        outcome.pixel_error_px = seen.corners[i].pixel - requested;
        outcome.error_m = measured_corner(scenario, seen, i) - aimed.range_m * ray;
      } else {
        const sim::CornerObservation seen =
            sim::observe_point(scenario, targets_world_m[i], settled, sim::kTargetingCornerStream, i);
        outcome.pixel_error_px = seen.pixel - requested;
        outcome.error_m = seen.camera_m - aimed.range_m * ray;
      }
      outcome.across_mm = (outcome.error_m - outcome.error_m.dot(ray) * ray).norm() * 1e3;
    }
    outcomes.push_back(outcome);
  }
  return outcomes;
}

std::vector<Eigen::Vector3d> rest_targets(const calib::Input& input) {
  const int rest = split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us()).rest;
  if (rest < 0) throw InputError("the sweep has no rest frame (both servos at their rest pulse)");
  const calib::Frame& f = input.frames[std::size_t(rest)];
  const std::size_t all = std::size_t(input.rig.board.corner_count());
  std::vector<Eigen::Vector3d> targets(all, Eigen::Vector3d::Constant(std::nan("")));
  for (const calib::CornerMeasurement& c : f.corners) targets[std::size_t(input.rig.board.index(c.row, c.col))] = c.camera_m;
  if (f.corners.size() != all || !std::all_of(targets.begin(), targets.end(), [](const Eigen::Vector3d& t) { return t.allFinite(); })) {
    throw InputError("frame " + std::to_string(f.frame) + " (the rest frame): " + std::to_string(f.corners.size()) +
                     " of " + std::to_string(all) + " corners; every corner is a target");
  }
  return targets;
}

std::vector<Eigen::Vector3d> targets_of(TargetSet set, const sim::Scenario& s, const calib::Input& input) {
  if (set == TargetSet::board) return rest_targets(input);
  const ServoMap& pan = s.truth.pan_servo;
  const ServoMap& tilt = s.truth.tilt_servo;
  double pan_low = 0.0, pan_high = 0.0, tilt_low = 0.0, tilt_high = 0.0;
  if (set == TargetSet::wide) {
    for (const calib::Frame& f : input.frames) {
      pan_low = std::min(pan_low, pan.angle_rad(f.pan_us));
      pan_high = std::max(pan_high, pan.angle_rad(f.pan_us));
      tilt_low = std::min(tilt_low, tilt.angle_rad(f.tilt_us));
      tilt_high = std::max(tilt_high, tilt.angle_rad(f.tilt_us));
    }
  } else {
    constexpr double kWorking = 0.61;  // of each joint's travel from rest to its limits
    pan_low = kWorking * pan.min_rad();
    pan_high = kWorking * pan.max_rad();
    tilt_low = kWorking * tilt.min_rad();
    tilt_high = kWorking * tilt.max_rad();
  }
  const Eigen::Vector3d board_centre =
      s.world_T_board * Eigen::Vector3d((s.board.cols - 1) * s.board.square_m / 2, (s.board.rows - 1) * s.board.square_m / 2, 0);
  const double distance_m = board_centre.norm();
  sim::Rng rng = sim::stream(s.seed, sim::kTargetStream);
  std::vector<Eigen::Vector3d> targets;
  for (int i = 0; i < kRangeTargets; ++i) {
    const double pan_rad = sim::uniform(rng, pan_low, pan_high);
    const double tilt_rad = sim::uniform(rng, tilt_low, tilt_high);
    const double range_m = sim::uniform(rng, 0.6, 2.25) * distance_m;
    targets.push_back(s.truth.world_from_camera(Eigen::Vector3d(0, 0, range_m), pan_rad, tilt_rad));
  }
  return targets;
}

MethodModel method_model(Method method, const sim::Scenario& scenario, const calib::Input& input,
                         const calib::Options& fit) {
  switch (method) {
    case Method::ideal: {
      // Only the sense in which each servo turns is taken from the rig (the user knows it).
      const PanTiltModel believed{scenario.truth.pan_axis, scenario.truth.tilt_axis, input.rig.pan_servo,
                                   input.rig.tilt_servo, input.rig.camera};
      return {ideal_counterpart(believed), AimSolver::ideal, std::nullopt};
    }
    case Method::paper: {
      // The paper's estimator fits one board placement: station 0's frames.
      calib::Input one_station = input;
      one_station.frames.erase(std::remove_if(one_station.frames.begin(), one_station.frames.end(),
                                              [](const calib::Frame& f) { return f.station != 0; }),
                               one_station.frames.end());
      calib::Options options;
      options.method = calib::Method::linear;
      return {calib::calibrate(one_station, options).model, AimSolver::jacobian_transpose, std::nullopt};
    }
    case Method::pantilt:
    case Method::pantilt_line: {
      calib::Options options = fit;
      options.method = fit.intrinsics == calib::Intrinsics::refine ? calib::Method::bundle : calib::Method::refined;
      options.servo_curves = method == Method::pantilt;
      const calib::Result result = calib::calibrate(input, options);
      return {result.model, AimSolver::newton, calib::model_uncertainty(result)};
    }
    case Method::oracle:
      return {sim::true_calibration(scenario), AimSolver::newton, std::nullopt};
  }
  throw InputError("unknown method");
}

namespace {

void check_options(const ExperimentOptions& options) {
  if (options.methods.empty()) throw InputError("the experiment needs at least one method");
  if (options.seeds.empty()) throw InputError("the experiment needs at least one seed");
}

/// Targets `targets` on `scenario` with a method's model; errors name the run.
MethodRun run_method(const sim::Scenario& scenario, Method method, const MethodModel& m,
                     const std::vector<Eigen::Vector3d>& targets, const ExperimentOptions& options,
                     const std::string& label) {
  try {
    TargetingOptions targeting;
    targeting.solver = m.solver;
    targeting.pixel = options.pixel;
    targeting.board_corners = options.targets == TargetSet::board;
    targeting.uncertainty = m.uncertainty;
    return {method, scenario.seed, metrics_of(run_targeting(scenario, m.model, targets, targeting))};
  } catch (const Error& e) {
    throw Error(label + " seed " + std::to_string(scenario.seed) + ", method " + to_string(method) + ": " + e.what());
  }
}

MethodModel model_or_error(Method method, const sim::Scenario& scenario, const calib::Input& input,
                           const std::string& label, const calib::Options& fit) {
  try {
    return method_model(method, scenario, input, fit);
  } catch (const Error& e) {
    throw Error(label + ", method " + to_string(method) + ": " + e.what());
  }
}

/// The runs of each seed (seed-major), then the summary per method.
void summarise(Experiment& experiment, const std::vector<std::vector<MethodRun>>& per_seed,
               const std::vector<Method>& methods) {
  for (const std::vector<MethodRun>& runs : per_seed) {
    experiment.runs.insert(experiment.runs.end(), runs.begin(), runs.end());
  }
  for (const Method method : methods) {
    MethodSummary summary;
    summary.method = method;
    for (double Metrics::*figure : figures()) {
      std::vector<double> values;
      for (const MethodRun& run : experiment.runs) {
        if (run.method == method) values.push_back(run.metrics.*figure);
      }
      summary.mean.*figure = mean(values);
      summary.spread.*figure = standard_deviation(values);
      summary.seeds = int(values.size());
    }
    for (const MethodRun& run : experiment.runs) {
      if (run.method == method) summary.failed += run.metrics.failed;
    }
    experiment.summary.push_back(summary);
  }
}

}  // namespace

Experiment run_experiment(const std::string& preset, const ExperimentOptions& options) {
  check_options(options);
  Experiment experiment;
  experiment.preset = preset;
  const auto scenario_of = [&](std::uint64_t seed) {
    sim::Scenario scenario = sim::scenario_by_name(preset, seed);
    if (options.stations) {
      if (*options.stations < 1) throw InputError("the sweep needs at least one board station");
      scenario.stations = *options.stations;
    }
    if (options.tilt_stations) {
      if (*options.tilt_stations < 0) throw InputError("the tilt stations cannot be fewer than none");
      scenario.tilt_stations = *options.tilt_stations;
    }
    return sim::with_servo_shape(scenario, options.servo_shape);
  };
  const sim::Scenario first = scenario_of(options.seeds.front());
  experiment.has_depth = first.sensor.has_depth;
  experiment.targets = options.targets == TargetSet::board ? first.board.corner_count() : kRangeTargets;
  experiment.target_set = options.targets;
  experiment.stations = sim::station_count(first);
  experiment.servo_shape = options.servo_shape;
  std::vector<std::vector<MethodRun>> per_seed(options.seeds.size());
  parallel_for(
      options.seeds.size(), options.threads,
      [&](std::size_t k) {
        const sim::Scenario scenario = scenario_of(options.seeds[k]);
        const calib::Input input = pipeline::input_from_sweep(scenario, sim::observe_sweep(scenario));
        const std::vector<Eigen::Vector3d> targets = targets_of(options.targets, scenario, input);
        const std::string label = preset + " seed " + std::to_string(scenario.seed);
        for (const Method method : options.methods) {
          per_seed[k].push_back(
              run_method(scenario, method, model_or_error(method, scenario, input, label, options.fit), targets, options,
                         preset));
        }
      },
      options.progress);
  summarise(experiment, per_seed, options.methods);
  return experiment;
}

Experiment run_experiment_on_dataset(const std::filesystem::path& directory, const ExperimentOptions& options) {
  check_options(options);
  const sim::Scenario truth = render::read_truth(directory);
  const io::Dataset dataset = io::read_dataset(directory);
  // Every method calibrates from the dataset as pt_calibrate does, with the noise model of the
  // sensor the truth describes: rgbd is Kinect v2's curve; another depth noise law is learned.
  pipeline::DatasetOptions input_options;
  input_options.noise.choice = !truth.sensor.has_depth ? pipeline::NoiseChoice::isotropic
                               : truth.sensor.depth_noise_law == sim::DepthNoise::kinect_v2 ? pipeline::NoiseChoice::rgbd
                                                                                              : pipeline::NoiseChoice::automatic;
  input_options.noise.pixel_sigma_px = std::max(truth.sensor.pixel_sigma_px, 0.01);
  input_options.threads = options.threads;
  const std::string label = directory.string();
  // A camera nobody calibrated: pantilt fits it with the rig as pt_calibrate does (the bundle
  // fit of the corners' pixels, the camera refined from the estimate), and the targets are
  // points the true rig's camera sees. The board's corners as targets and the methods that
  // fit 3D corners need the camera first (with calibrateCamera's estimate in its place they
  // are as far off as it is: up to 700 px on random strong lenses); told before the images
  // are searched.
  const bool camera_to_estimate = !dataset.rig.intrinsics_given;
  const std::string rig_yaml = (directory / "rig.yaml").string();
  calib::Options fit = options.fit;
  if (camera_to_estimate) {
    if (options.targets == TargetSet::board) {
      throw InputError(rig_yaml + ": camera: gives the image size only; the board's corners as targets are measured "
                       "through the camera's intrinsics: use --targets wide or full, or give the intrinsics in rig.yaml");
    }
    for (const Method method : options.methods) {
      if (method != Method::pantilt && method != Method::pantilt_line && method != Method::oracle) {
        throw InputError(rig_yaml + ": camera: gives the image size only; method " + to_string(method) +
                         " needs the camera's intrinsics (ideal aims through rig.yaml's camera, paper fits 3D corners "
                         "measured through it): with a camera to estimate, --methods pantilt, pantilt-line and oracle");
      }
    }
    fit.intrinsics = calib::Intrinsics::refine;
  }
  const pipeline::DatasetInput found = pipeline::dataset_input(dataset, input_options);
  if (camera_to_estimate && !found.from_images) {
    throw InputError(rig_yaml + ": camera: gives the image size only, and " + directory.string() +
                     " has no images: a camera to estimate is fitted to the corners' pixels, which only the images "
                     "give (corners.csv holds 3D corners)");
  }
  const calib::Input& input = found.input;
  std::vector<MethodModel> models;
  for (const Method method : options.methods) models.push_back(model_or_error(method, truth, input, label, fit));
  const std::vector<Eigen::Vector3d> targets = targets_of(options.targets, truth, input);

  Experiment experiment;
  experiment.preset = label;
  experiment.has_depth = truth.sensor.has_depth;
  experiment.targets = int(targets.size());
  experiment.target_set = options.targets;
  int highest_station = 0;
  for (const calib::Frame& f : input.frames) highest_station = std::max(highest_station, f.station);
  experiment.stations = highest_station + 1;
  std::vector<std::vector<MethodRun>> per_seed(options.seeds.size());
  parallel_for(
      options.seeds.size(), options.threads,
      [&](std::size_t k) {
        sim::Scenario scenario = truth;
        scenario.seed = options.seeds[k];  // the targeting's draws; the calibration is the dataset's
        for (std::size_t m = 0; m < options.methods.size(); ++m) {
          per_seed[k].push_back(run_method(scenario, options.methods[m], models[m], targets, options, label));
        }
      },
      options.progress);
  summarise(experiment, per_seed, options.methods);
  return experiment;
}

std::optional<PredictionCheck> prediction_check(const Experiment& experiment, Method method) {
  std::vector<double> mm, px, observed_mm, predicted_mm, observed_px, predicted_px;
  for (const MethodRun& run : experiment.runs) {
    if (run.method != method || !(run.metrics.predicted_mm > 0.0)) continue;
    mm.push_back(run.metrics.across_rmse_mm / run.metrics.predicted_mm);
    px.push_back(run.metrics.rmse_px / run.metrics.predicted_px);
    observed_mm.push_back(run.metrics.across_rmse_mm);
    predicted_mm.push_back(run.metrics.predicted_mm);
    observed_px.push_back(run.metrics.rmse_px);
    predicted_px.push_back(run.metrics.predicted_px);
  }
  if (mm.empty()) return std::nullopt;
  PredictionCheck check;
  check.seeds = int(mm.size());
  check.observed_mm = mean(observed_mm);
  check.predicted_mm = mean(predicted_mm);
  check.observed_px = mean(observed_px);
  check.predicted_px = mean(predicted_px);
  check.mm_mean = mean(mm);
  check.mm_sd = standard_deviation(mm);
  check.px_mean = mean(px);
  check.px_sd = standard_deviation(px);
  return check;
}

std::string format_markdown(const Experiment& experiment) {
  const MethodSummary* pantilt = nullptr;
  const MethodSummary* oracle = nullptr;
  for (const MethodSummary& s : experiment.summary) {
    if (s.method == Method::pantilt) pantilt = &s;
    if (s.method == Method::oracle) oracle = &s;
  }
  std::ostringstream out;
  const int seeds = experiment.summary.empty() ? 0 : experiment.summary.front().seeds;
  const char* set = experiment.target_set == TargetSet::board  ? "the board's corners at rest"
                    : experiment.target_set == TargetSet::wide ? "points over the swept range"
                                                               : "points over the working range";
  out << "Targeting on `" << experiment.preset << "` ("
      << (experiment.has_depth ? "RGB-D" : experiment.target_set == TargetSet::board ? "RGB only, 3D by PnP" : "RGB only")
      << "): " << experiment.targets << " targets x " << seeds << " seed" << (seeds == 1 ? "" : "s") << " (" << set
      << "; " << experiment.stations << " board station" << (experiment.stations == 1 ? "" : "s")
      << (experiment.servo_shape == sim::ServoShape::straight   ? "; straight servos"
          : experiment.servo_shape == sim::ServoShape::s_shaped ? "; S-shaped servos"
                                                                  : "")
      << (seeds == 1 ? ").\n\n" : "), mean +- sd over the seeds.\n\n");
  out << "| method | RMSE px | MAE X px | MAE Y px | RMSE mm | MAE X mm | MAE Y mm | MAE Z mm |"
      << (pantilt ? " RMSE mm / pantilt |" : "") << (oracle ? " RMSE mm / oracle |" : "") << " failed |\n";
  out << "|---|---|---|---|---|---|---|---|" << (pantilt ? "---|" : "") << (oracle ? "---|" : "") << "---|\n";
  char cell[64];
  for (const MethodSummary& s : experiment.summary) {
    out << "| " << to_string(s.method) << " |";
    for (double Metrics::*figure : figures()) {
      std::snprintf(cell, sizeof cell, " %.2f +- %.2f |", s.mean.*figure, s.spread.*figure);
      out << cell;
    }
    for (const MethodSummary* against : {pantilt, oracle}) {
      if (against == nullptr) continue;
      std::snprintf(cell, sizeof cell, " %.2f |", against->mean.rmse_mm > 0 ? s.mean.rmse_mm / against->mean.rmse_mm : 0.0);
      out << cell;
    }
    out << " " << s.failed << " |\n";
  }
  for (const MethodSummary& s : experiment.summary) {
    const std::optional<PredictionCheck> check = prediction_check(experiment, s.method);
    if (!check) continue;
    char text[320];
    std::snprintf(text, sizeof text,
                  "\n%s's predicted 1-sigma errors against the observed (RMS over RMS, 1 is honest): %.2f +- %.2f across "
                  "the ray (observed %.2f mm, predicted %.2f mm), %.2f +- %.2f in the image (observed %.2f px, predicted "
                  "%.2f px).\n",
                  to_string(s.method), check->mm_mean, check->mm_sd, check->observed_mm, check->predicted_mm, check->px_mean,
                  check->px_sd, check->observed_px, check->predicted_px);
    out << text;
  }
  return out.str();
}

std::string format_csv(const Experiment& experiment) {
  std::ostringstream out;
  out << "preset,method,seed,targets,failed,rmse_px,mae_x_px,mae_y_px,rmse_mm,mae_x_mm,mae_y_mm,mae_z_mm,target_set,stations,"
         "across_rmse_mm,predicted_mm,predicted_px\n";
  char cell[32];
  for (const MethodRun& run : experiment.runs) {
    out << experiment.preset << "," << to_string(run.method) << "," << run.seed << "," << run.metrics.targets << ","
        << run.metrics.failed;
    for (double Metrics::*figure : figures()) {
      std::snprintf(cell, sizeof cell, ",%.6g", run.metrics.*figure);
      out << cell;
    }
    out << "," << to_string(experiment.target_set) << "," << experiment.stations;
    for (const double v : {run.metrics.across_rmse_mm, run.metrics.predicted_mm, run.metrics.predicted_px}) {
      std::snprintf(cell, sizeof cell, ",%.6g", v);
      out << cell;
    }
    out << "\n";
  }
  return out.str();
}

}  // namespace pantilt::eval
