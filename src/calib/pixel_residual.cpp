// PixelResidual::Create (pixel_residual.hpp): the only instantiation of its automatic
// differentiation.
#include "pixel_residual.hpp"

namespace pantilt::calib::detail {

ceres::CostFunction* PixelResidual::Create(const Eigen::Vector2d& pixel, const Eigen::Vector3d& corner_board_m,
                                           double sigma_px) {
  return new ceres::AutoDiffCostFunction<PixelResidual, 2, 6, 6, 1, 1, 6, 9>(
      new PixelResidual(pixel, corner_board_m, sigma_px));
}

}  // namespace pantilt::calib::detail
