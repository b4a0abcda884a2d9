// Fit statistics (not installed): what a fit's residuals say of it at its solution, summarised
// alike for every method and always of the final model: each frame's residuals and the RMS,
// the outliers against the residuals' own robust scale, the reduced chi-square of the inliers'
// whitened residuals (a gross outlier neither inflates the sigmas nor reads as a misfit), the
// covariance's scale, and a misfit the user is told of.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "internal.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// How a fit measures a corner against its model's prediction (the corner in the frame's camera,
/// by the final model).
class CornerMetric {
 public:
  virtual ~CornerMetric() = default;
  /// The residual whitened by the fit's noise model (unit variance a row when it holds).
  virtual Eigen::VectorXd whitened(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const = 0;
  /// Where the measurement puts the corner in the camera frame, by the final model.
  virtual Eigen::Vector3d measured(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const = 0;
};

/// The 3D fits' metric: each corner's 3D position whitened by its noise (its own covariance, or
/// the noise model in its ray basis).
class CornerMetric3d : public CornerMetric {
 public:
  explicit CornerMetric3d(const NoiseModel& noise) : noise_(noise) {}
  Eigen::VectorXd whitened(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const override;
  Eigen::Vector3d measured(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const override;

 private:
  NoiseModel noise_;
};

/// The pixel fit's metric: each corner's pixel against the final camera's projection, whitened
/// by its covariance, and on RGB-D its depth; the measured corner is its pixel's ray, by the
/// final camera, at its measured depth (at the prediction's without one).
class CornerMetricPixels : public CornerMetric {
 public:
  CornerMetricPixels(const NoiseModel& noise, const PinholeCamera& camera) : noise_(noise), camera_(camera) {}
  Eigen::VectorXd whitened(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const override;
  Eigen::Vector3d measured(const CornerMeasurement& corner, const Eigen::Vector3d& predicted) const override;

 private:
  NoiseModel noise_;
  PinholeCamera camera_;
};

/// The whitened residual's norm beyond which a corner is an outlier, in units of the residuals'
/// robust scale (Options::outlier_threshold_sigma times it). The scale is the median norm over
/// a unit normal's, floored at a tenth of the noise model's: residuals far below the noise
/// model (noise-free input) have no outliers among them.
constexpr double kOutlierScaleFloor = 0.1;

/// Residual statistics of a model over every frame (`metric`: the fit's), into `result`: each
/// frame's corners' residuals, their RMS (mm) and outliers (whitened norm beyond the threshold
/// times the robust scale), the outlier frames (over a quarter of their corners), the inliers'
/// RMS. Returns the
/// chi-square of the inliers' whitened residuals and their rows.
struct InlierChiSquare {
  double chi_square = 0.0;
  int rows = 0;
};
InlierChiSquare residual_statistics(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                                    const WorldCorners& world, const Options& options, const CornerMetric& metric,
                                    Result& result);

/// A reduced chi-square above this (residuals 5 times their noise model) is a misfit to tell
/// the user about: well-modelled data give about 1 (1 to 2 on the presets).
constexpr double kMisfit = 25.0;

/// The chi-square over its degrees of freedom (0 when undetermined).
double reduced_chi_square(double chi_square, int residuals, int parameters);

/// The reduced chi-square of the whitened residuals (1 when switched off or undetermined).
double variance_factor(const Options& options, double chi_square, int residuals, int parameters);

/// What a fit's summary needs beyond its residuals: its parameters' count; for a misfit's
/// diagnostic, what was fitted and whether the camera was held.
struct FitTally {
  int parameters = 0;
  Measured measured = Measured::corners_3d;
  bool camera_held = true;
};

/// The fit's summary at its solution, into `result`: residual_statistics, the reduced
/// chi-square of the inliers and a diagnostic of a misfit (residuals far above their noise
/// model, or many frames whose corners are outliers against the residuals' own robust scale,
/// which a noise model that is off by a factor does not fool). Returns the covariance's scale
/// (variance_factor).
double summarise_fit(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                     const WorldCorners& world, const Options& options, const CornerMetric& metric,
                     const FitTally& tally, Result& result);

}  // namespace pantilt::calib::detail
