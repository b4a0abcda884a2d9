// Fit statistics (fit_statistics.hpp).
#include "fit_statistics.hpp"

#include <algorithm>
#include <cmath>

#include "pantilt/core/detail/robust.hpp"
#include "whitening.hpp"

namespace pantilt::calib::detail {

using pantilt::detail::kMedianNorm3;
using pantilt::detail::median;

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

void residual_statistics(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                         const WorldCorners& world, const Options& options,
                         Result& result, double* chi_square) {
  std::vector<std::vector<double>> whitened(input.frames.size());
  std::vector<double> all;
  double sum_squares = 0.0;
  int count = 0;
  double chi2 = 0.0;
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
      const Eigen::Vector3d error = c.camera_m - predicted;
      const Eigen::Vector2d seen_px = c.pixel.allFinite() ? c.pixel : model.camera.project(c.camera_m);
      frame.corner_seen_px.push_back(seen_px);
      frame.corner_residual_px.push_back(seen_px - model.camera.project(predicted));
      const double norm = (whitening(input.noise, c) * error).norm();
      chi2 += norm * norm;
      whitened[k].push_back(norm);
      all.push_back(norm);
      frame.corner_mm.push_back(error.norm() * 1e3);
      frame.corner_camera_m.push_back(c.camera_m);
      frame.corner_error_m.push_back(error);
      frame_squares += error.squaredNorm();
      ++count;
    }
    frame.rms_mm = f.corners.empty() ? 0.0 : std::sqrt(frame_squares / double(f.corners.size())) * 1e3;
    sum_squares += frame_squares;
    result.frames.push_back(frame);
  }
  double scale = 1.0;
  if (options.scale_by_residuals && !all.empty()) {
    scale = std::max(median(all) / kMedianNorm3, 1e-12);
  }
  result.outlier_corners = 0;
  result.outlier_frames = 0;
  for (std::size_t k = 0; k < input.frames.size(); ++k) {
    FrameResidual& frame = result.frames[k];
    for (const double norm : whitened[k]) frame.outliers += norm > options.outlier_threshold_sigma * scale;
    result.outlier_corners += frame.outliers;
    if (frame.outliers * 4 > int(input.frames[k].corners.size())) ++result.outlier_frames;
  }
  result.corners_used = count;
  result.frames_used = int(input.frames.size());
  result.rms_residual_mm = count > 0 ? std::sqrt(sum_squares / count) * 1e3 : 0.0;
  if (chi_square != nullptr) *chi_square = chi2;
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
                     const WorldCorners& world, const Options& options, const FitTally& tally, Result& result) {
  double corners_chi_square = 0.0;
  residual_statistics(input, angles, model, world, options, result, &corners_chi_square);
  const double chi_square = tally.chi_square.value_or(corners_chi_square);
  const int rows = tally.chi_square ? tally.rows : 3 * result.corners_used;
  const double factor = variance_factor(options, chi_square, rows, tally.parameters);
  result.reduced_chi_square = reduced_chi_square(chi_square, rows, tally.parameters);
  diagnose_misfit(tally, result);
  return factor;
}

}  // namespace pantilt::calib::detail
