// PixelResidual::Create and DepthResidual::Create (pixel_residual.hpp): the only
// instantiations of their automatic differentiation.
#include "pixel_residual.hpp"

namespace pantilt::calib::detail {

ceres::CostFunction* PixelResidual::Create(const Eigen::Vector2d& pixel, const Eigen::Vector3d& corner_board_m,
                                           const Eigen::Matrix2d& whitening) {
  return new ceres::AutoDiffCostFunction<PixelResidual, 2, 6, 6, 1, 1, 6, 9, 1>(
      new PixelResidual(pixel, corner_board_m, whitening));
}

ceres::CostFunction* DepthResidual::Create(double depth_m, const Eigen::Vector3d& corner_board_m, double sigma_m) {
  return new ceres::AutoDiffCostFunction<DepthResidual, 1, 6, 6, 1, 1, 6, 1>(
      new DepthResidual(depth_m, corner_board_m, sigma_m));
}

}  // namespace pantilt::calib::detail
