// Variance component estimation (not installed): the learned noise model's components from a
// fit's residual rows, each row's variance a known combination of them.
#pragma once

#include <array>
#include <vector>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// The components' variances, in NoiseComponents' order: lateral_px^2 (px^2), lateral_m^2,
/// depth_m^2 (m^2), depth_per_m2^2 (m^2 / m^4).
using Variances = std::array<double, 4>;

Variances variances_of(const NoiseComponents& components);
NoiseComponents components_of(const Variances& variances);

/// One residual row: its variance is sum_k theta_k q[k]; `squared` its squared residual (in
/// the units the q give), `leverage` the share of it the fit took up (FitCovariance).
struct ComponentRow {
  Variances q{};
  double squared = 0.0;
  double leverage = 0.0;
};

/// The rows of a 3D corner measured at `measured_m` whose residual (measured less the model,
/// unwhitened) is `error_m`, with its whitened rows' leverages (across, across, along the ray:
/// ray_basis's order): across, its lateral variance (z / fx)^2 theta_0 + theta_1; along, its
/// depth variance taken along the ray, (range / z)^2 (theta_2 + z^4 theta_3).
void add_corner_rows(const Eigen::Vector3d& measured_m, const Eigen::Vector3d& error_m, double fx_px,
                     const double* leverages, std::vector<ComponentRow>& rows);

struct ComponentEstimate {
  Variances variances{};
  Variances sigma{};  ///< 1-sigma of each variance
};

/// The components' restricted maximum likelihood on the rows (Helmert's equations iterated:
/// sum_l N_kl theta_l = u_k, N_kl = sum_r (1 - h_r) q_rk q_rl / v_r^2, u_k = sum_r q_rk e_r^2 /
/// v_r^2 at the current row variances v_r), from `start` brought to the rows' median scale, the
/// leverages held, rows beyond 5 of their sigmas left out (gross outliers); their covariance
/// from the rows' information, (1/2 sum_r (1 - h_r) q_r q_r^T / v_r^2)^-1. No variance goes
/// below its `floor` (held there: a noise-free input would take them all to zero).
ComponentEstimate estimate_components(const std::vector<ComponentRow>& rows, const Variances& start,
                                      const Variances& floor);

/// NoiseComponents' 1-sigma (of each standard deviation) from an estimate.
NoiseComponents component_sigmas(const ComponentEstimate& estimate);

/// The largest relative change of the rows' variances between two sets of components.
double largest_variance_change(const std::vector<ComponentRow>& rows, const Variances& a, const Variances& b);

}  // namespace pantilt::calib::detail
