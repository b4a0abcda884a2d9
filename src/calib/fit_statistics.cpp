// Fit statistics (fit_statistics.hpp).
#include "fit_statistics.hpp"

#include <algorithm>
#include <cmath>

#include "pantilt/core/detail/robust.hpp"
#include "whitening.hpp"

namespace pantilt::calib::detail {

using pantilt::detail::median;
using pantilt::detail::median_norm;

WorldCorners rest_corners(const Input& input, int rest) {
  WorldCorners world;
  for (const CornerMeasurement& c : input.frames[std::size_t(rest)].corners) world[{0, c.row, c.col}] = c.camera_m;
  return world;
}

PanTiltModel model_from(const Input& input, const Line& pan, const Line& tilt, const ServoMap& pan_servo,
                        const ServoMap& tilt_servo) {
  return PanTiltModel{RotationAxis(pan.direction, pan.point), RotationAxis(tilt.direction, tilt.point), pan_servo,
                      tilt_servo, input.rig.camera};
}

Eigen::VectorXd CornerMetric3d::whitened(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const {
  return whitening(noise_, corner) * (corner.camera_m - predicted);
}

Eigen::Vector3d CornerMetric3d::measured(const CornerMeasurement& corner, const Eigen::Vector3d&) const {
  return corner.camera_m;
}

Eigen::VectorXd CornerMetricPixels::whitened(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const {
  const bool depth = std::isfinite(corner.depth_m);
  Eigen::VectorXd rows(depth ? 3 : 2);
  rows.head<2>() = pixel_whitening(corner, noise_) * (camera_.project(predicted) - corner.pixel);
  if (depth) rows[2] = (predicted.z() - corner.depth_m) / noise_.depth_sigma_m(corner.depth_m);
  return rows;
}

Eigen::Vector3d CornerMetricPixels::measured(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const {
  return camera_.unproject(corner.pixel, std::isfinite(corner.depth_m) ? corner.depth_m : predicted.z());
}

InlierChiSquare residual_statistics(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                                    const WorldCorners& world, const Options& options, const CornerMetric& metric,
                                    Result& result) {
  struct Whitened {
    double norm = 0.0;
    int rows = 0;
    double squared_m2 = 0.0;  ///< |measured - predicted|^2
  };
  std::vector<std::vector<Whitened>> whitened(input.frames.size());
  std::vector<double> normalised;  // each corner's norm over a unit normal's of its rows
  int count = 0;
  result.frames.clear();
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    const Frame& f = input.frames[k];
    FrameResidual frame;
    frame.frame = f.frame;
    double frame_squares = 0.0;
    for (const CornerMeasurement& c : f.corners) {
      const auto found = world.find({f.station, c.row, c.col});
      if (found == world.end()) continue;
      const Eigen::Vector3d predicted = model.camera_from_world(found->second, angles[k].pan_rad, angles[k].tilt_rad);
      const Eigen::Vector3d measured = metric.measured(c, predicted);
      const Eigen::Vector3d error = measured - predicted;
      const Eigen::Vector2d seen_px = c.pixel.allFinite() ? c.pixel : model.camera.project(c.camera_m);
      frame.corner_seen_px.push_back(seen_px);
      frame.corner_residual_px.push_back(seen_px - model.camera.project(predicted));
      const Eigen::VectorXd rows = metric.whitened(c, predicted);
      whitened[k].push_back({rows.norm(), int(rows.size()), error.squaredNorm()});
      normalised.push_back(rows.norm() / median_norm(int(rows.size())));
      frame.corner_mm.push_back(error.norm() * 1e3);
      frame.corner_camera_m.push_back(measured);
      frame.corner_error_m.push_back(error);
      frame_squares += error.squaredNorm();
      ++count;
    }
    frame.rms_mm = f.corners.empty() ? 0.0 : std::sqrt(frame_squares / double(f.corners.size())) * 1e3;
    result.frames.push_back(frame);
  }
  double scale = 1.0;
  if (options.scale_by_residuals && !normalised.empty()) scale = std::max(median(normalised), kOutlierScaleFloor);
  InlierChiSquare inliers;
  double inlier_squares = 0.0;
  result.outlier_corners = 0;
  result.outlier_frames = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    FrameResidual& frame = result.frames[k];
    for (const Whitened& w : whitened[k]) {
      if (w.norm > options.outlier_threshold_sigma * scale) {
        ++frame.outliers;
        continue;
      }
      inliers.chi_square += w.norm * w.norm;
      inliers.rows += w.rows;
      inlier_squares += w.squared_m2;
    }
    result.outlier_corners += frame.outliers;
    frame.outlier_frame = frame.outliers * 4 > int(input.frames[k].corners.size());
    if (frame.outlier_frame) ++result.outlier_frames;
  }
  result.corners_used = count;
  result.frames_used = int(input.frames.size());
  const int inlier_corners = count - result.outlier_corners;
  result.rms_residual_mm = inlier_corners > 0 ? std::sqrt(inlier_squares / inlier_corners) * 1e3 : 0.0;
  return inliers;
}

double reduced_chi_square(double chi_square, int residuals, int parameters) {
  return residuals > parameters ? chi_square / (residuals - parameters) : 0.0;
}

double variance_factor(const Options& options, double chi_square, int residuals, int parameters) {
  return options.scale_by_residuals && residuals > parameters ? chi_square / (residuals - parameters) : 1.0;
}

namespace {

void diagnose_misfit(const FitTally& tally, Result& result) {
  Diagnostic d;
  d.measured = tally.measured;
  d.camera_held = tally.camera_held;
  if (result.reduced_chi_square > kMisfit) {
    d.code = Diagnostic::Code::misfit;
    d.ratio = std::sqrt(result.reduced_chi_square);
  } else if (result.outlier_frames * 5 > result.frames_used) {
    d.code = Diagnostic::Code::misfit_frames;
    d.count = result.outlier_frames;
    d.of = result.frames_used;
  } else {
    return;
  }
  add_diagnostic(result, d);
}

}  // namespace

double summarise_fit(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                     const WorldCorners& world, const Options& options, const CornerMetric& metric,
                     const FitTally& tally, Result& result) {
  const InlierChiSquare inliers = residual_statistics(input, angles, model, world, options, metric, result);
  const double factor = variance_factor(options, inliers.chi_square, inliers.rows, tally.parameters);
  result.reduced_chi_square = reduced_chi_square(inliers.chi_square, inliers.rows, tally.parameters);
  diagnose_misfit(tally, result);
  return factor;
}

}  // namespace pantilt::calib::detail
