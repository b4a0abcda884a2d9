// The predicted pointing error (pointing_error.hpp): first-order propagation of the calibration's
// 1-sigma uncertainties and the servos' settling scatter to the target.
#include "pantilt/core/pointing_error.hpp"

#include <algorithm>
#include <cmath>

#include "pantilt/core/projection_uncertainty.hpp"

namespace pantilt {
namespace {

double square(double v) { return v * v; }

/// How fast a bending map's slope varies over its calibrated range (rad/us^2): its largest
/// departure from the chord's slope over the half-width of the range; 0 for a line.
double slope_variation(const ServoMap& map) {
  if (map.curve().empty()) return 0.0;
  const double low = map.calibrated_low_us(), high = map.calibrated_high_us();
  if (!(high > low)) return 0.0;
  const double chord = map.mean_slope_rad_per_us();
  double most = 0.0;
  constexpr int kSamples = 64;
  for (int i = 0; i <= kSamples; ++i) {
    const double pulse = low + (high - low) * i / kSamples;
    most = std::max(most, std::abs(map.slope_rad_per_us(pulse) - chord));
  }
  return most / ((high - low) / 2);
}

/// The part of `v` across the unit direction `d`.
Eigen::Vector3d across(const Eigen::Vector3d& v, const Eigen::Vector3d& d) { return v - v.dot(d) * d; }

}  // namespace

JointSigma joint_sigma(double direction_deg, double point_mm, double gain_pct, double bend_sigma_deg, double settle_deg) {
  const auto known = [](double v) { return std::isfinite(v) ? v : 0.0; };
  return {deg_to_rad(known(direction_deg)), known(point_mm) / 1e3, known(gain_pct) / 100, deg_to_rad(known(bend_sigma_deg)),
          deg_to_rad(known(settle_deg)), {}};
}

SweepBends sweep_bends(double bow_deg, double bow_sigma_deg, double s_bend_deg, double s_bend_sigma_deg) {
  const auto known = [](double v) { return std::isfinite(v) ? deg_to_rad(v) : 0.0; };
  return {known(bow_deg), known(bow_sigma_deg), known(s_bend_deg), known(s_bend_sigma_deg)};
}

CameraSigma camera_sigma(double fx_px, double fy_px, double cx_px, double cy_px) {
  const auto known = [](double v) { return std::isfinite(v) ? v : 0.0; };
  return {(known(fx_px) + known(fy_px)) / 2, std::hypot(known(cx_px), known(cy_px)) / std::sqrt(2.0), std::nullopt};
}

double map_angle_sigma_rad(const ServoMap& map, const JointSigma& sigma, double pulse_us) {
  const double low = map.calibrated_low_us(), high = map.calibrated_high_us();
  if (!std::isfinite(low)) return std::abs(sigma.gain_rel * map.angle_rad(pulse_us));
  const double rest = map.rest_us();
  const double inside = std::clamp(pulse_us, low, high);
  const double reach = std::max({std::abs(low - rest), std::abs(high - rest), 1.0});
  const double u = (inside - rest) / reach;
  // The bend's sigma is of its largest departure, which a curve through rest reaches near the
  // range's far end: about quadratic in the distance from rest.
  double variance = square(sigma.gain_rel * map.angle_rad(inside)) + square(sigma.bend_rad * u * u);
  if (pulse_us == inside) return std::sqrt(variance);
  const double beyond_us = std::abs(pulse_us - inside);
  const auto [below, above] = map.beyond_slopes_rad_per_us();
  const double slope = pulse_us < inside ? below : above;
  const double slope_sigma = sigma.gain_rel * slope + 2 * sigma.bend_rad / reach;
  // What the sweep cannot see: how the slope changes beyond it. As fast as it changed over the
  // range, and at least as a bow v does: a hobby servo's prior (kServoSlopeChange over its
  // half-travel) weighed against the sweep's own bow (SweepBends: its term of degree 2, b +- s at
  // the range's farther end, where the prior's is t = 0.5 v a^2): v times the RMS of that term's
  // posterior under N(0, t^2) over t, sqrt((w b)^2 + w s^2) / t with w = t^2 / (t^2 + s^2). A
  // sweep that cannot tell (s >> t) leaves the prior; one that shows no bow where it could
  // lowers it, one that shows a bow raises it. A curve follows the bend to the range's end, so
  // what it misses beyond grows from there, 0.5 v d^2 at d us beyond; a line may hide a bend over
  // the range too small to tell, and goes on with the chord's slope, so a bow v departs from it
  // from rest: 0.5 v (x^2 - a^2) at x us from rest, a the range's end (a line on the desk rig's
  // bending servos missed 1.5x its prediction with 0.5 v d^2).
  double bow = kServoSlopeChange * slope / map.half_travel_us();
  const SweepBends& sweep = sigma.sweep;
  if (const double t = 0.5 * bow * reach * reach; sweep.bow_sigma_rad > 0.0 && t > 0.0) {
    const double w = square(t) / (square(t) + square(sweep.bow_sigma_rad));
    bow *= std::sqrt(square(w * sweep.bow_rad) + w * square(sweep.bow_sigma_rad)) / t;
  }
  const double variation = std::max(slope_variation(map), bow);
  const double edge_us = std::abs(inside - rest), far_us = std::abs(pulse_us - rest);
  const double unseen = map.curve().empty() ? 0.5 * variation * (far_us * far_us - edge_us * edge_us)
                                            : 0.5 * variation * beyond_us * beyond_us;
  // An S-bend (the sweep's term of degree 3, c +- s at the range's farther end) grows as the cube
  // of the distance from rest, c (x / a)^3, of which the straight line the map goes on with takes
  // about the part c x / a: beyond the range it departs from that line by the growth of
  // c (u^3 - u) since the range's end, u = x / a. No prior: hobby servos are not known to bend
  // as an S, but some do (by a degree over their travel), and a sweep of the centre barely sees
  // it: c^2 is taken as its unbiased estimate c^2 - s^2 (0 where negative), which over many
  // servos predicts their mean square and a threshold of evidence would drop.
  const double s_bend = std::sqrt(std::max(0.0, square(sweep.s_bend_rad) - square(sweep.s_bend_sigma_rad)));
  const auto cubic = [&](double x_us) { return std::pow(x_us / reach, 3) - x_us / reach; };
  const double unseen_s = s_bend * std::abs(cubic(far_us) - cubic(edge_us));
  variance += square(slope_sigma * beyond_us) + square(unseen) + square(unseen_s);
  return std::sqrt(variance);
}

PointingError predicted_pointing_error(const PanTiltModel& model, const ModelUncertainty& uncertainty, double pan_rad,
                                       double tilt_rad, double pan_us, double tilt_us, double range_m,
                                       const Eigen::Vector2d& pixel) {
  const Eigen::Vector3d ray = model.camera.ray(pixel);
  const Eigen::Vector3d target = model.world_from_camera(range_m * ray, pan_rad, tilt_rad);
  // Each joint's lever: how far the target moves across the ray per radian of that joint.
  constexpr double kStep_rad = 1e-6;
  const auto lever = [&](double d_pan, double d_tilt) {
    const Eigen::Vector3d moved = model.camera_from_world(target, pan_rad + d_pan, tilt_rad + d_tilt);
    return across(moved - range_m * ray, ray).norm() / kStep_rad;
  };
  const double pan_lever_m = lever(kStep_rad, 0.0), tilt_lever_m = lever(0.0, kStep_rad);
  // Each angle: the servo's settling scatter, the firmware's pulse step (uniform over one step),
  // and the map's uncertainty at the pulse the servo lands by (the pulse less half its backlash).
  const auto angle_sigma = [](const ServoMap& map, const JointSigma& sigma, double pulse_us) {
    const double landing_us = pulse_us - map.backlash_us() / 2;
    const double step_rad = map.slope_rad_per_us(landing_us) * kPulseStep_us / std::sqrt(12.0);
    return std::sqrt(square(sigma.settle_rad) + square(step_rad) + square(map_angle_sigma_rad(map, sigma, landing_us)));
  };
  const double pan_angle_sigma = angle_sigma(model.pan_servo, uncertainty.pan, pan_us);
  const double tilt_angle_sigma = angle_sigma(model.tilt_servo, uncertainty.tilt, tilt_us);
  double variance_m2 = square(pan_lever_m * pan_angle_sigma) + square(tilt_lever_m * tilt_angle_sigma);
  for (const auto& [angle, sigma] : {std::pair{pan_rad, uncertainty.pan}, std::pair{tilt_rad, uncertainty.tilt}}) {
    variance_m2 += square(range_m * std::abs(angle) * sigma.direction_rad) + square(2 * std::sin(std::abs(angle) / 2) * sigma.point_m);
  }
  const PinholeCamera& camera = model.camera;
  const double focal_px = (camera.fx + camera.fy) / 2;
  const double off_centre_px = (pixel - camera.principal_point()).norm();
  const double ray_sigma_rad =
      uncertainty.camera.covariance
          ? projection_sigma_px(camera, *uncertainty.camera.covariance, pixel) / focal_px
          : std::hypot(off_centre_px * uncertainty.camera.focal_px / (focal_px * focal_px),
                       std::sqrt(2.0) * uncertainty.camera.principal_px / focal_px);
  variance_m2 += square(range_m * ray_sigma_rad);
  const double sigma_m = std::sqrt(variance_m2);
  return {sigma_m * 1e3, focal_px * sigma_m / range_m};
}

}  // namespace pantilt
