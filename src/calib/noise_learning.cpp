// Noise learning (noise_learning.hpp).
#include "noise_learning.hpp"

#include <algorithm>
#include <cmath>

#include "bundle_fit.hpp"
#include "culprit.hpp"
#include "held_quantities.hpp"

namespace pantilt::calib::detail {

std::optional<NoiseEstimate> pnp_pixel_noise(const Input& input) {
  double squares = 0.0;
  int dof = 0;
  for (const Frame& f : input.frames) {
    int corners = 0;
    double frame_squares = 0.0;
    for (const CornerMeasurement& c : f.corners) {
      if (c.covariance_m2.isZero() || !c.pixel.allFinite()) continue;
      frame_squares += (input.rig.camera.project(c.camera_m) - c.pixel).squaredNorm();
      ++corners;
    }
    if (corners <= 3) continue;
    squares += frame_squares;
    dof += 2 * corners - 6;
  }
  if (dof == 0) return std::nullopt;
  NoiseEstimate estimate;
  estimate.components = {std::sqrt(squares / dof), 0.0, 0.0, 0.0};
  estimate.sigma = {estimate.components.lateral_px / std::sqrt(2.0 * dof), 0.0, 0.0, 0.0};
  estimate.fits = 1;
  return estimate;
}

RigidFit rigid_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options,
                                  const RigidStart& start, Input& learned, std::optional<NoiseEstimate>& estimate) {
  learned = input;
  RigidFit fit = calibrate_rigid(learned, sweeps, options, start);
  if (input.noise.kind != NoiseModel::Kind::learned || !options.learn_noise) return fit;
  if (fit.component_rows.empty()) {
    // PnP corners: their covariances' scale is the detector's pixel noise, which is what the
    // poses' reprojection residuals show.
    estimate = pnp_pixel_noise(input);
    if (estimate) {
      learned.noise.learned.lateral_px = estimate->components.lateral_px;
      fit.result.learned_noise = estimate;
    }
    return fit;
  }
  // Every component starts above zero, so that the estimate may move each one.
  NoiseComponents first = input.noise.learned;
  first.lateral_px = std::max(first.lateral_px, 0.01);
  first.lateral_m = std::max(first.lateral_m, 1e-5);
  first.depth_m = std::max(first.depth_m, 1e-5);
  first.depth_per_m2 = std::max(first.depth_per_m2, 1e-5);
  Variances current = variances_of(first);
  // No part below a hundredth of where it started: no sensor is that exact, and noise-free
  // input (tests) would otherwise weigh by zero sigmas.
  Variances floor = current;
  for (double& v : floor) v *= 1e-4;
  estimate = learn_components(fit, current, floor, [&](const NoiseComponents& components, RigidFit& last) {
    learned.noise.learned = components;
    RigidStart again = start;
    again.warm = &last;
    last = calibrate_rigid(learned, sweeps, options, again);
    return true;
  });
  learned.noise.learned = estimate->components;
  fit.result.learned_noise = estimate;
  return fit;
}

namespace {

/// Whether a result tells a misfit already (its residuals far beyond their noise model).
bool has_misfit(const Result& result) {
  return std::any_of(result.diagnostics.begin(), result.diagnostics.end(), [](const Diagnostic& d) {
    return d.code == Diagnostic::Code::misfit || d.code == Diagnostic::Code::misfit_frames ||
           d.code == Diagnostic::Code::noise_beyond_images || d.code == Diagnostic::Code::held_camera_did_not_converge;
  });
}

/// The final bundle fit's misfit, if any (its learned pixel noise beyond the images' own, or its
/// residuals beyond a given noise model), and the held quantity it is due to, into its result.
Result diagnosed(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid,
                 const NoiseModel& noise, const BundleFit& fit) {
  Result result = fit.result;
  if (fit.fell_back) return result;  // the rigid fit's result: it told its own
  if (result.learned_noise) {
    if (const auto d = noise_beyond_images(result.learned_noise->components.lateral_px, input.image_pixel_sigma_px)) {
      add_diagnostic(result, *d);
    }
  }
  // A held quantity that would take up much of the residuals is a misfit too, where the noise
  // learned stays within the images' bound (a focal length 5 % off in an RGB-only sweep at one
  // distance: the gains and the board's distance take up most of it).
  const bool held_explains = std::any_of(result.held_tests.begin(), result.held_tests.end(), [](const HeldTest& t) {
    return t.quantity != HeldQuantity::rest_pulse && t.statistic > chi_square_limit(t.dof) && t.explained >= kHeldShare;
  });
  if (has_misfit(result) || held_explains) {
    if (const auto culprit = find_culprit(input, sweeps, options, rigid, noise, fit)) add_diagnostic(result, *culprit);
  }
  return result;
}

}  // namespace

Result bundle_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid) {
  NoiseModel noise = input.noise;
  const bool learning = noise.kind == NoiseModel::Kind::learned && options.learn_noise;
  // The pixels start from the detector's noise as given (NoiseModel::pixel_sigma_px): the 3D corners'
  // lateral part may be at its floor (noise-free 3D corners), and a start far below the
  // pixels' scatter would make the robust loss take every corner for an outlier.
  if (learning) noise.learned.lateral_px = input.noise.pixel_sigma_px;
  BundleFit fit = calibrate_bundle(input, sweeps, options, rigid, noise);
  if (!learning || fit.fell_back) {
    fit.result.learned_noise = rigid.result.learned_noise;
    return diagnosed(input, sweeps, options, rigid, noise, fit);
  }
  noise.learned.lateral_m = 0.0;
  Variances current = variances_of(noise.learned);
  // Floors as the 3D fit's, a hundredth of each sigma it learned.
  Variances floor = current;
  for (double& v : floor) v *= 1e-4;
  // Without depths (RGB only) the depth components are none of this fit's.
  if (std::none_of(fit.component_rows.begin(), fit.component_rows.end(), [](const ComponentRow& r) { return r.q[2] > 0.0; })) {
    current[2] = current[3] = floor[2] = floor[3] = 0.0;
  }
  fit.result.learned_noise = learn_components(fit, current, floor, [&](const NoiseComponents& components, BundleFit& last) {
    noise.learned = components;
    BundleFit refit = calibrate_bundle(input, sweeps, options, rigid, noise, &last);
    if (refit.fell_back) return false;  // it fell back to the rigid fit: keep the last
    last = std::move(refit);
    return true;
  });
  return diagnosed(input, sweeps, options, rigid, noise, fit);
}

}  // namespace pantilt::calib::detail
