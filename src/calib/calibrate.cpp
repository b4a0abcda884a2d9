// calibrate(): the method names, the dispatch, and the per-sweep methods' result. The parts of
// the estimator live each in its own file (docs/architecture.md, "calib"): moves and joint
// views (moves), the servo-map fit (servo_map_fit), fit statistics (fit_statistics), the Ceres
// problem pieces (fit_problem), the rigid and refined fit (rigid_fit), the bundle fit
// (bundle_fit), noise learning (noise_learning, noise_components), whitening, the input checks
// (validate), the closed form and the sign convention (linear), the per-sweep geometric fit
// (joint) and the uncertainties (covariance).
#include "pantilt/calib/calibrate.hpp"

#include <algorithm>
#include <cmath>

#include "fit_statistics.hpp"
#include "internal.hpp"
#include "moves.hpp"
#include "noise_learning.hpp"
#include "pantilt/core/error.hpp"
#include "rigid_fit.hpp"

namespace pantilt::calib {

const char* to_string(Method method) {
  switch (method) {
    case Method::linear: return "linear";
    case Method::joint: return "joint";
    case Method::rigid: return "rigid";
    case Method::refined: return "refined";
    case Method::bundle: return "bundle";
  }
  return "?";
}

Method method_from_string(const std::string& name) {
  if (name == "linear") return Method::linear;
  if (name == "joint") return Method::joint;
  if (name == "rigid") return Method::rigid;
  if (name == "refined") return Method::refined;
  if (name == "bundle") return Method::bundle;
  throw InputError("unknown calibration method '" + name + "': use rigid, refined, bundle, joint or linear");
}

namespace {

using detail::Line;

std::vector<int> with_rest(int rest, const std::vector<int>& sweep) {
  std::vector<int> frames{rest};
  frames.insert(frames.end(), sweep.begin(), sweep.end());
  return frames;
}

/// The closed-form (linear) or per-sweep geometric (joint) axes with the nominal servo maps,
/// angles as commanded, as the paper does.
Result calibrate_per_sweep(const Input& input, const SweepSplit& sweeps, const Options& options, Line pan, Line tilt) {
  const std::array<detail::JointView, 2> joints = detail::joint_views(input, sweeps);
  detail::orient_sweep(input, joints[0], sweeps.rest, pan);
  detail::orient_sweep(input, joints[1], sweeps.rest, tilt);
  Result result;
  result.method = options.method;
  result.noise = input.noise.kind;
  result.model = detail::model_from(input, pan, tilt, input.rig.pan_servo, input.rig.tilt_servo);
  std::vector<JointAngles> commanded;
  for (const Frame& f : input.frames) commanded.push_back(result.model.angles_from_pulses(f.pan_us, f.tilt_us));
  detail::residual_statistics(input, commanded, result.model, detail::rest_corners(input, sweeps.rest), options,
                              detail::CornerMetric3d(input.noise), result);
  const double not_estimated = std::nan("");
  result.pan = {not_estimated, not_estimated, not_estimated};
  result.tilt = {not_estimated, not_estimated, not_estimated};
  return result;
}

/// The per-sweep methods' maps with the pulses they were fitted over (every frame's, each
/// servo; the other methods' maps have them from servo_map).
Result with_calibrated_ranges(const Input& input, Result result) {
  for (const auto& [map, pulse] : {std::pair{&result.model.pan_servo, &Frame::pan_us}, std::pair{&result.model.tilt_servo, &Frame::tilt_us}}) {
    const auto [low, high] = detail::calibrated_range(input, pulse);
    *map = map->with_calibrated_range(low, high);
  }
  return result;
}

/// The sweeps' frames of one station (the rest frame is station 0's).
SweepSplit of_station(const Input& input, const SweepSplit& sweeps, int station) {
  const auto keep = [&](const std::vector<int>& frames) {
    std::vector<int> kept;
    for (const int k : frames) {
      if (input.frames[std::size_t(k)].station == station) kept.push_back(k);
    }
    return kept;
  };
  return {sweeps.rest, keep(sweeps.pan), keep(sweeps.tilt), keep(sweeps.mixed)};
}

}  // namespace

const char* to_string(NoiseModel::Kind kind) {
  switch (kind) {
    case NoiseModel::Kind::isotropic: return "isotropic";
    case NoiseModel::Kind::rgbd: return "rgbd";
    case NoiseModel::Kind::learned: return "learned";
  }
  return "?";
}

const char* to_string(NoiseWeighting weighting) {
  switch (weighting) {
    case NoiseWeighting::isotropic: return "isotropic";
    case NoiseWeighting::rgbd: return "rgbd";
    case NoiseWeighting::learned: return "learned";
    case NoiseWeighting::own_covariances: return "own covariances";
  }
  return "?";
}

NoiseWeighting weighting_of(NoiseModel::Kind kind) {
  switch (kind) {
    case NoiseModel::Kind::isotropic: return NoiseWeighting::isotropic;
    case NoiseModel::Kind::rgbd: return NoiseWeighting::rgbd;
    case NoiseModel::Kind::learned: break;
  }
  return NoiseWeighting::learned;
}

NoiseWeighting noise_weighting(const Input& input, const Result& result) {
  // The pixel fit weighs pixels and depths, never the 3D corners' covariances.
  if (result.method == Method::bundle) return weighting_of(result.noise);
  for (const Frame& f : input.frames) {
    for (const CornerMeasurement& c : f.corners) {
      if (!c.covariance_m2.isZero()) return NoiseWeighting::own_covariances;
    }
  }
  return weighting_of(result.noise);
}

std::string noise_name(const Input& input, const Result& result) { return to_string(noise_weighting(input, result)); }

namespace detail {

void check_options(const Options& options) {
  const auto refuse = [](const std::string& what) { throw InputError("calib::Options: " + what); };
  if (!(options.robust_scale_sigma >= 0.0 && std::isfinite(options.robust_scale_sigma))) {
    refuse("robust_scale_sigma must be 0 (no robust loss) or a positive number of sigmas");
  }
  if (!(options.outlier_threshold_sigma > 0.0 && std::isfinite(options.outlier_threshold_sigma))) {
    refuse("outlier_threshold_sigma must be a positive number of sigmas");
  }
  if (options.max_iterations < 1) refuse("max_iterations must be at least 1");
}

}  // namespace detail

namespace {

/// The axes_crossed diagnostic, when both axes lie over 45 deg from where a pan-tilt rig has
/// them (diagnostics.hpp).
void tell_crossed_axes(const Input& input, Result& result) {
  const double pan_deg = rad_to_deg(line_angle_rad(result.model.pan_axis, Eigen::Vector3d::UnitY()));
  const double tilt_deg = rad_to_deg(line_angle_rad(result.model.tilt_axis, Eigen::Vector3d::UnitX()));
  if (!(pan_deg > 45.0 && tilt_deg > 45.0)) return;
  Diagnostic d;
  d.code = Diagnostic::Code::axes_crossed;
  d.suggested = {pan_deg, tilt_deg};
  d.count = int(split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us()).mixed.size());
  detail::add_diagnostic(result, d);
}

Result calibrate_by_method(const Input& input, const Options& options) {
  detail::check_options(options);
  const SweepSplit all = detail::split_and_validate(input);
  // The closed-form starts and the measured turn angles come from the rest frame's board
  // (station 0); the fits then take every station.
  const SweepSplit sweeps = of_station(input, all, 0);
  const bool stations = std::any_of(input.frames.begin(), input.frames.end(), [](const Frame& f) { return f.station != 0; });
  if (stations && (options.method == Method::linear || options.method == Method::joint)) {
    throw InputError(std::string("the ") + to_string(options.method) +
                     " method fits one board placement; these frames see several stations: use rigid, refined or bundle");
  }
  const Line pan = detail::linear_axis(input, with_rest(sweeps.rest, sweeps.pan));
  const Line tilt = detail::linear_axis(input, with_rest(sweeps.rest, sweeps.tilt));
  switch (options.method) {
    case Method::linear:
      return with_calibrated_ranges(input, calibrate_per_sweep(input, sweeps, options, pan, tilt));
    case Method::joint:
      return with_calibrated_ranges(
          input, calibrate_per_sweep(input, sweeps, options,
                                     detail::joint_axis(input, with_rest(sweeps.rest, sweeps.pan), pan, options),
                                     detail::joint_axis(input, with_rest(sweeps.rest, sweeps.tilt), tilt, options)));
    case Method::rigid:
    case Method::bundle:
    case Method::refined:
      break;
  }
  Input learned;
  std::optional<NoiseEstimate> estimate;
  detail::RigidStart start;
  start.lines = {pan, tilt};
  // The rigid fit is the pixel fit's start: with intrinsics far off (a poor calibrateCamera
  // estimate to be refined, or given ones that are wrong: an fx 10 % long alone) it may stop
  // short of converging, and the pixel fit goes on, which tests the held intrinsics and names
  // the one that is off.
  start.only_a_start = options.method == Method::bundle;
  const detail::RigidFit rigid = detail::rigid_with_learned_noise(input, sweeps, options, start, learned, estimate);
  if (options.method == Method::rigid) return rigid.result;
  if (options.method == Method::refined) {
    detail::RigidStart refine;
    refine.lines = {pan, tilt};
    refine.refine = rigid.servo_priors;
    Result refined = detail::calibrate_rigid(learned, sweeps, options, refine).result;
    refined.iterations += rigid.result.iterations;
    refined.learned_noise = estimate;
    return refined;
  }
  return detail::bundle_with_learned_noise(learned, sweeps, options, rigid);
}

}  // namespace

Result calibrate(const Input& input, const Options& options) {
  Result result = calibrate_by_method(input, options);
  tell_crossed_axes(input, result);
  return result;
}

ModelUncertainty model_uncertainty(const Result& result) {
  const auto joint = [](const JointUncertainty& u) {
    JointSigma sigma = joint_sigma(u.direction_deg, u.point_mm, u.gain_pct, u.bend_sigma_deg, u.settle_deg);
    sigma.sweep = sweep_bends(u.sweep_bow_deg, u.sweep_bow_sigma_deg, u.sweep_s_bend_deg, u.sweep_s_bend_sigma_deg);
    return sigma;
  };
  ModelUncertainty u{joint(result.pan), joint(result.tilt), {}};
  if (const std::optional<CameraUncertainty>& c = result.camera) {
    u.camera = camera_sigma(c->fx_px, c->fy_px, c->cx_px, c->cy_px);
    u.camera.covariance = c->covariance;
  }
  return u;
}

}  // namespace pantilt::calib
