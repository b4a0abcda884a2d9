// Fit statistics (not installed): what a fit's residuals say of it at its solution, summarised
// alike for every method: each frame's residuals and the RMS, the outliers against the
// residuals' robust scale, the reduced chi-square of the whitened residuals, the covariance's
// scale, and a misfit the user is told of.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "internal.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// Residual statistics of a model over every frame: per-frame RMS (mm), the chi-square of
/// the whitened residuals, and the outliers: corners whose whitened residual exceeds the
/// threshold in units of the residuals' robust scale (their median norm over that of a 3D
/// unit normal, 1.538), so that gross outliers do not hide themselves by inflating it.
void residual_statistics(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                         const WorldCorners& world, const Options& options, Result& result, double* chi_square);

/// A reduced chi-square above this (residuals 5 times their noise model) is a misfit to tell
/// the user about: well-modelled data give about 1 (1 to 2 on the presets).
constexpr double kMisfit = 25.0;

/// The chi-square over its degrees of freedom (0 when undetermined).
double reduced_chi_square(double chi_square, int residuals, int parameters);

/// The reduced chi-square of the whitened residuals (1 when switched off or undetermined).
double variance_factor(const Options& options, double chi_square, int residuals, int parameters);

/// What a fit's chi-square is over: its whitened residuals' chi-square (none: the 3D corners',
/// residual_statistics's, three rows a corner), its rows and parameters; for a misfit's
/// diagnostic, what was fitted and whether the camera was held.
struct FitTally {
  std::optional<double> chi_square;
  int rows = 0;
  int parameters = 0;
  Measured measured = Measured::corners_3d;
  bool camera_held = true;
};

/// The fit's summary at its solution, into `result`: residual_statistics, the reduced
/// chi-square and a diagnostic of a misfit (residuals far above their noise model, or many frames
/// whose corners are outliers against the residuals' own robust scale, which a noise model that
/// is off by a factor does not fool). Returns the covariance's scale (variance_factor).
double summarise_fit(const Input& input, const std::vector<JointAngles>& angles, const PanTiltModel& model,
                     const WorldCorners& world, const Options& options, const FitTally& tally, Result& result);

}  // namespace pantilt::calib::detail
