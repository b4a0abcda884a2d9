// Variance component estimation (noise_components.hpp).
#include "noise_components.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "pantilt/core/detail/robust.hpp"
#include "whitening.hpp"

namespace pantilt::calib::detail {

Variances variances_of(const NoiseComponents& c) {
  return {c.lateral_px * c.lateral_px, c.lateral_m * c.lateral_m, c.depth_m * c.depth_m, c.depth_per_m2 * c.depth_per_m2};
}

NoiseComponents components_of(const Variances& v) {
  return {std::sqrt(v[0]), std::sqrt(v[1]), std::sqrt(v[2]), std::sqrt(v[3])};
}

void add_corner_rows(const Eigen::Vector3d& measured_m, const Eigen::Vector3d& error_m, double fx_px,
                     const double* leverages, std::vector<ComponentRow>& rows) {
  const Eigen::Matrix3d basis = ray_basis(measured_m);
  const double z = measured_m.z();
  const double along = std::pow(measured_m.norm() / z, 2);
  for (int k = 0; k < 3; ++k) {
    ComponentRow row;
    row.q = k < 2 ? Variances{std::pow(z / fx_px, 2), 1.0, 0.0, 0.0} : Variances{0.0, 0.0, along, along * std::pow(z, 4)};
    row.squared = std::pow(basis.row(k).dot(error_m), 2);
    row.leverage = leverages[k];
    rows.push_back(row);
  }
}

namespace {

/// Rows whose residual exceeds this many of their sigmas are left out of the estimate.
constexpr double kTrim = 5.0;

double variance(const ComponentRow& row, const Variances& theta) {
  double v = 0.0;
  for (std::size_t k = 0; k < theta.size(); ++k) v += theta[k] * row.q[k];
  return v;
}

}  // namespace

ComponentEstimate estimate_components(const std::vector<ComponentRow>& rows, const Variances& start,
                                      const Variances& floor) {
  Variances theta = start;
  // The start brought to the rows' scale first (the median of a chi-square of one degree of
  // freedom is kMedianChiSquare1, 0.4549), so that the trimming below keeps the rows a scale off would not.
  std::vector<double> ratios;
  for (const ComponentRow& row : rows) {
    const double v = variance(row, theta);
    if (v > 0.0) ratios.push_back(row.squared / v);
  }
  if (ratios.empty()) return {theta, {}};
  const double start_scale = std::max(pantilt::detail::median(ratios) / pantilt::detail::kMedianChiSquare1, 1e-12);
  for (std::size_t k = 0; k < theta.size(); ++k) theta[k] = std::max(theta[k] * start_scale, floor[k]);
  // Helmert's equations, iterated: sum_l N_kl theta_l = u_k with N_kl = sum_r (1 - h_r) q_rk
  // q_rl / v_r^2 and u_k = sum_r q_rk e_r^2 / v_r^2 at the current variances v_r (at their
  // solution, each component's share of the squared residuals is its share of the degrees of
  // freedom: restricted maximum likelihood). A component the solution takes below its floor
  // is held there and the others solved again.
  for (int iteration = 0; iteration < 100; ++iteration) {
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    Eigen::Vector4d right = Eigen::Vector4d::Zero();
    for (const ComponentRow& row : rows) {
      const double v = variance(row, theta);
      // Gross outliers (the robust loss's to hold off) would set the noise by themselves:
      // rows over kTrim^2 times their variance are left out (a normal row, once in 1.7
      // million).
      if (!(v > 0.0) || row.squared > kTrim * kTrim * v) continue;
      const Eigen::Vector4d q(row.q[0], row.q[1], row.q[2], row.q[3]);
      normal += std::max(0.0, 1.0 - row.leverage) * q * q.transpose() / (v * v);
      right += q * row.squared / (v * v);
    }
    std::array<bool, 4> held{};
    Variances next = theta;
    for (int pass = 0; pass < 4; ++pass) {
      std::vector<int> free;
      Eigen::Vector4d fixed = Eigen::Vector4d::Zero();
      for (int k = 0; k < 4; ++k) {
        if (held[std::size_t(k)] || !(normal(k, k) > 0.0)) {
          fixed[k] = floor[std::size_t(k)];
          next[std::size_t(k)] = floor[std::size_t(k)];
        } else {
          free.push_back(k);
        }
      }
      if (free.empty()) break;
      const Eigen::Index n = Eigen::Index(free.size());
      Eigen::MatrixXd a(n, n);
      Eigen::VectorXd b(n);
      for (Eigen::Index i = 0; i < n; ++i) {
        b[i] = right[free[std::size_t(i)]] - normal.row(free[std::size_t(i)]).dot(fixed);
        for (Eigen::Index j = 0; j < n; ++j) a(i, j) = normal(free[std::size_t(i)], free[std::size_t(j)]);
      }
      // Scaled to unit diagonal: the components' units differ by many orders.
      const Eigen::VectorXd d = a.diagonal().cwiseSqrt().cwiseInverse();
      const Eigen::VectorXd x = d.asDiagonal() * (d.asDiagonal() * a * d.asDiagonal()).ldlt().solve(d.asDiagonal() * b);
      bool clamped = false;
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::size_t k = std::size_t(free[std::size_t(i)]);
        if (!(x[i] > floor[k])) {
          held[k] = true;
          clamped = true;
        }
        next[k] = x[i];
      }
      if (!clamped) break;
    }
    double change = 0.0;
    for (std::size_t k = 0; k < theta.size(); ++k) {
      next[k] = std::max(next[k], floor[k]);
      change = std::max(change, std::abs(next[k] - theta[k]) / std::max(theta[k], floor[k]));
    }
    theta = next;
    if (change < 1e-6) break;
  }
  // The information on the variances: 1/2 sum (1 - h) q q^T / v^2, inverted over the
  // components the rows carry.
  Eigen::Matrix4d information = Eigen::Matrix4d::Zero();
  for (const ComponentRow& row : rows) {
    const double v = variance(row, theta);
    if (!(v > 0.0) || row.squared > kTrim * kTrim * v) continue;
    const Eigen::Vector4d q(row.q[0], row.q[1], row.q[2], row.q[3]);
    information += 0.5 * std::max(0.0, 1.0 - row.leverage) * q * q.transpose() / (v * v);
  }
  ComponentEstimate estimate;
  estimate.variances = theta;
  // A component no row carries has no information: its sigma is left at 0.
  Eigen::Vector4d scale = information.diagonal().cwiseSqrt();
  for (int k = 0; k < 4; ++k) scale[k] = scale[k] > 0.0 ? 1.0 / scale[k] : 0.0;
  Eigen::Matrix4d scaled = scale.asDiagonal() * information * scale.asDiagonal();
  for (int k = 0; k < 4; ++k) {
    if (scale[k] == 0.0) scaled(k, k) = 1.0;
  }
  // Components that trade against each other over a narrow range of depths have a nearly
  // singular information: a small ridge keeps their sigmas large but finite.
  scaled += 1e-9 * Eigen::Matrix4d::Identity();
  const Eigen::Matrix4d covariance = scale.asDiagonal() * scaled.ldlt().solve(Eigen::Matrix4d::Identity()) * scale.asDiagonal();
  for (int k = 0; k < 4; ++k) estimate.sigma[std::size_t(k)] = std::sqrt(std::max(0.0, covariance(k, k)));
  return estimate;
}

NoiseComponents component_sigmas(const ComponentEstimate& estimate) {
  // The delta method, sigma(sqrt(theta)) = sigma(theta) / (2 sqrt(theta)), while theta is well
  // above its sigma; near zero the sigma of the standard deviation is sqrt(sigma(theta)).
  Variances out{};
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double theta = estimate.variances[k];
    const double sigma = estimate.sigma[k];
    out[k] = theta > sigma ? sigma / (2 * std::sqrt(theta)) : std::sqrt(sigma);
  }
  return {out[0], out[1], out[2], out[3]};
}

double largest_variance_change(const std::vector<ComponentRow>& rows, const Variances& a, const Variances& b) {
  double change = 0.0;
  for (const ComponentRow& row : rows) {
    const double va = variance(row, a);
    if (va > 0.0) change = std::max(change, std::abs(variance(row, b) / va - 1.0));
  }
  return change;
}

}  // namespace pantilt::calib::detail
