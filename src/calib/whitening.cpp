// Whitening (whitening.hpp).
#include "whitening.hpp"

#include <Eigen/Cholesky>
#include <cmath>

namespace pantilt::calib::detail {

Eigen::Matrix3d ray_basis(const Eigen::Vector3d& measured_m) {
  const Eigen::Vector3d u = measured_m.normalized();
  const Eigen::Vector3d other = std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d across = (other - other.dot(u) * u).normalized();
  Eigen::Matrix3d basis;
  basis.row(0) = across;
  basis.row(1) = u.cross(across);
  basis.row(2) = u;
  return basis;
}

Eigen::Matrix3d whitening(const NoiseModel& noise, const CornerMeasurement& corner) {
  if (!corner.covariance_m2.isZero()) {
    const Eigen::LLT<Eigen::Matrix3d> factor(corner.covariance_m2);
    return factor.matrixL().solve(Eigen::Matrix3d::Identity());
  }
  const Eigen::Vector3d& measured_m = corner.camera_m;
  if (noise.kind == NoiseModel::Kind::isotropic) return Eigen::Matrix3d::Identity() / noise.sigma_m;
  const double z = measured_m.z();
  const double range = measured_m.norm();
  // A depth error dz moves the point along its ray by dz * range / z.
  const double axial = noise.depth_sigma_m(z) * range / z;
  const double lateral = noise.lateral_sigma_m(z);
  return Eigen::Vector3d(1 / lateral, 1 / lateral, 1 / axial).asDiagonal() * ray_basis(measured_m);
}

Eigen::Matrix2d pixel_whitening(const CornerMeasurement& c, const NoiseModel& noise) {
  const double scale = noise.kind == NoiseModel::Kind::learned ? noise.pixel_sigma_px / noise.learned.lateral_px : 1.0;
  if (c.pixel_covariance_px2.isZero()) return scale * Eigen::Matrix2d::Identity() / noise.pixel_sigma_px;
  return scale * c.pixel_covariance_px2.llt().matrixL().solve(Eigen::Matrix2d::Identity());
}

}  // namespace pantilt::calib::detail
