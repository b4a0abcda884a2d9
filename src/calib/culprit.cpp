// What a misfit is due to (culprit.hpp).
#include "culprit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "held_quantities.hpp"
#include "pantilt/core/detail/robust.hpp"
#include "pantilt/core/error.hpp"

namespace pantilt::calib::detail {

std::optional<Diagnostic> noise_beyond_images(double learned_px, double predicted_px) {
  if (!(std::isfinite(learned_px) && std::isfinite(predicted_px) && predicted_px > 0)) return std::nullopt;
  const double bound = std::max(kImageNoiseFactor * predicted_px, predicted_px + kDetectorAllowance_px);
  if (!(learned_px > bound)) return std::nullopt;
  Diagnostic d;
  d.code = Diagnostic::Code::noise_beyond_images;
  d.measured = Measured::pixels;
  d.learned = learned_px;
  d.predicted = predicted_px;
  d.ratio = learned_px / predicted_px;
  return d;
}

std::optional<Diagnostic> find_culprit(const Input& input, const SweepSplit& sweeps, const Options& options,
                                       const RigidFit& rigid, const NoiseModel& noise, const BundleFit& final_fit) {
  if (!(final_fit.cost > 0.0)) return std::nullopt;
  std::optional<Diagnostic> best;
  for (const HeldQuantity quantity : held_quantities(options)) {
    const std::vector<int> camera = camera_parameters(quantity);
    Freed freed;
    for (const int i : camera) freed.camera[std::size_t(i)] = true;
    freed.board_scale = quantity == HeldQuantity::square_size;
    BundleFit refit;
    try {
      refit = calibrate_bundle(input, sweeps, options, rigid, noise, &final_fit, freed);
    } catch (const Error&) {
      continue;  // freeing it does not converge: not what the misfit is due to
    }
    if (!(refit.cost > 0.0)) continue;
    const double share = 1.0 - refit.cost / final_fit.cost;
    if (share < kCulpritShare || (best && share <= best->ratio)) continue;
    Diagnostic d;
    d.code = Diagnostic::Code::held_quantity_off;
    d.quantity = quantity;
    d.ratio = share;
    if (freed.board_scale) {
      d.given = {input.rig.board.square_m};
      d.suggested = {input.rig.board.square_m * refit.board_scale};
      d.sigma = {input.rig.board.square_m * refit.board_scale_sigma};
    } else {
      for (const int i : camera) {
        d.given.push_back(final_fit.camera[std::size_t(i)]);
        d.suggested.push_back(refit.camera[std::size_t(i)]);
        d.sigma.push_back(refit.camera_sigma[std::size_t(i)]);
      }
    }
    best = d;
  }
  if (best && best->quantity == HeldQuantity::square_size) {
    if (const auto measured = square_from_depth(input)) {
      char text[160];
      std::snprintf(text, sizeof text, "the depth images measure them at %.2f mm (+- %.2f)", measured->first * 1e3,
                    measured->second * 1e3);
      best->detail = text;
    }
  }
  return best;
}

std::optional<std::pair<double, double>> square_from_depth(const Input& input) {
  const Checkerboard& board = input.rig.board;
  std::vector<double> scales;
  for (const Frame& f : input.frames) {
    std::vector<const CornerMeasurement*> seen;
    for (const CornerMeasurement& c : f.corners) {
      if (std::isfinite(c.depth_m)) seen.push_back(&c);
    }
    if (seen.size() < 6) continue;
    Eigen::Matrix3Xd model(3, Eigen::Index(seen.size()));
    Eigen::Matrix3Xd measured(3, Eigen::Index(seen.size()));
    for (std::size_t i = 0; i < seen.size(); ++i) {
      model.col(Eigen::Index(i)) = board.corner_m(seen[i]->row, seen[i]->col);
      measured.col(Eigen::Index(i)) = seen[i]->camera_m;
    }
    const Eigen::Matrix4d similarity = Eigen::umeyama(model, measured, true);
    scales.push_back(similarity.topLeftCorner<3, 3>().col(0).norm());
  }
  if (scales.size() < 3) return std::nullopt;
  std::vector<double> sorted = scales;
  const double scale = pantilt::detail::median(sorted);
  std::vector<double> deviations;
  for (const double s : scales) deviations.push_back(std::abs(s - scale));
  const double spread = pantilt::detail::median(deviations) / pantilt::detail::kMedianAbsNormal;
  // The median of n values scatters about 1.25 times as much as their mean.
  return std::pair{scale * board.square_m, 1.25 * spread / std::sqrt(double(scales.size())) * board.square_m};
}

}  // namespace pantilt::calib::detail
