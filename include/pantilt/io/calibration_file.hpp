/// @file calibration_file.hpp
/// The calibration file (`format: pantilt-calibration/1`, YAML; see docs/calibration-file.md):
/// the camera intrinsics and, per joint, the axis direction and point, the servo map and its
/// limits. Reading validates every key and names file, line and key in its errors; writing is
/// atomic (a temporary file renamed over the target), so a failure never leaves half a file.
#pragma once

#include <array>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/pointing_error.hpp"

namespace pantilt::io {

inline constexpr const char* kCalibrationFormat = "pantilt-calibration/1";

/// One joint's 1-sigma uncertainties, as pt_calibrate estimates them.
struct JointEstimate {
  double sigma_direction_deg = 0.0;
  double sigma_point_mm = 0.0;
  double sigma_gain_pct = 0.0;  ///< NaN when the gain was not estimated (nominal)
  /// A bending map's largest departure from its tangent at rest over the calibrated range
  /// (ServoMap::bend_extreme), signed, and its 1-sigma; NaN for a straight map.
  double bend_deg = std::numeric_limits<double>::quiet_NaN();
  double sigma_bend_deg = std::numeric_limits<double>::quiet_NaN();
  /// The servo's own scatter about its map, move to move (calib::JointUncertainty::settle_deg);
  /// NaN when not estimated.
  double sigma_settle_deg = std::numeric_limits<double>::quiet_NaN();
  /// What the sweep's moves told of the bend (calib::JointUncertainty::sweep_*): its terms of
  /// degree 2 and 3 at the farthest move from rest (signed) and their 1-sigma; NaN when not
  /// measured (a file from before 2026-12-22). The predicted error beyond the sweep takes them.
  double sweep_bow_deg = std::numeric_limits<double>::quiet_NaN();
  double sigma_sweep_bow_deg = std::numeric_limits<double>::quiet_NaN();
  double sweep_s_bend_deg = std::numeric_limits<double>::quiet_NaN();
  double sigma_sweep_s_bend_deg = std::numeric_limits<double>::quiet_NaN();
};

/// Where the camera's intrinsics came from: given (rig.yaml or a camera file), refined (given,
/// then fitted with the rig), estimated (from the sweep, no intrinsics given), or nominal (none
/// given nor needed: a guess from the image size).
enum class CameraSource { given, refined, estimated, nominal };
/// The calibration file's names: "given", "refined", "estimated", "nominal".
const char* to_string(CameraSource source);
/// The source a name stands for; throws InputError for any other name.
CameraSource camera_source_from_string(const std::string& name);

/// Where the camera's intrinsics came from (the `camera:` section's `source`), and when the
/// calibration refined them, their 1-sigma.
struct CameraEstimate {
  /// to_string of a CameraSource: the file's word for it (read_calibration checks it).
  std::string source = "given";
  /// When the calibration fitted them: 1-sigma of fx, fy, cx, cy (px) and of k1, k2, p1, p2,
  /// k3 (0: held).
  std::optional<std::array<double, 9>> sigma;
  /// Then also the projection's 1-sigma over the image (calib::CameraUncertainty::projection):
  /// its RMS and its largest (px); NaN when not known.
  double sigma_projection_rms_px = std::numeric_limits<double>::quiet_NaN();
  double sigma_projection_max_px = std::numeric_limits<double>::quiet_NaN();
  /// And the intrinsics' covariance behind them (`covariance`: 81 numbers, row by row, in
  /// OpenCV's order fx, fy, cx, cy, k1, k2, p1, p2, k3; px^2, px and unitless), which aiming uses
  /// for each pixel's ray (pointing_error.hpp); older files have none.
  std::optional<Eigen::Matrix<double, 9, 9>> covariance;
};

/// How the calibration was made (the `fit:` section).
/// A learned noise model's components (calib::NoiseComponents, here in mm), each with its
/// 1-sigma, and the fits it took.
struct LearnedNoise {
  double lateral_px = 0.0;
  double sigma_lateral_px = 0.0;
  double lateral_mm = 0.0;
  double sigma_lateral_mm = 0.0;
  double depth_mm = 0.0;
  double sigma_depth_mm = 0.0;
  double depth_mm_per_m2 = 0.0;  ///< the depth sigma's z^2 part: mm per m^2 of depth squared
  double sigma_depth_mm_per_m2 = 0.0;
  int fits = 0;
};

struct FitSummary {
  std::string method;
  std::string dataset;
  std::string date;  ///< ISO 8601, UTC (utc_timestamp())
  std::string tool;  ///< "pt_calibrate (pantilt) 0.1.0"
  int frames = 0;
  int corners = 0;
  int outlier_corners = 0;
  int outlier_frames = 0;
  double rms_residual_mm = 0.0;
  std::optional<double> rms_residual_px;  ///< bundle: the corners' pixel residuals
  /// The corners' noise model: "learned", "rgbd", "isotropic" or "own covariances" (PnP);
  /// empty in files written before it was recorded.
  std::string noise;
  std::optional<LearnedNoise> learned_noise;
};

/// What a calibration file holds: the model, and when a calibration made it, the estimates'
/// uncertainties and the fit summary.
struct Calibration {
  Calibration() = default;
  Calibration(const PanTiltModel& calibrated_model) : model(calibrated_model) {}  // NOLINT: implicit on purpose

  PanTiltModel model;
  std::optional<CameraEstimate> camera;
  std::optional<JointEstimate> pan;
  std::optional<JointEstimate> tilt;
  std::optional<FitSummary> fit;
};

/// Throws FileError when the file cannot be read, InputError when its content is not a valid
/// calibration ("calib.yaml:7: pan.gain_rad_per_us: must be positive ...").
/// Now, as FitSummary::date holds it: "2026-12-16T17:45:36Z".
std::string utc_timestamp();

Calibration read_calibration(const std::filesystem::path& path);

/// Parses calibration YAML text; `source_name` stands for the file in messages.
Calibration parse_calibration(const std::string& yaml_text, const std::string& source_name);

/// The YAML text of a calibration (doubles written so they read back exactly).
std::string format_calibration(const Calibration& calibration);

/// The calibration's uncertainties as aiming predicts its error from them
/// (AimOptions::uncertainty); empty when the file has none (a nominal or hand-written model).
/// Values the file leaves out count as 0.
std::optional<ModelUncertainty> model_uncertainty(const Calibration& calibration);

/// Writes atomically; throws FileError on failure, leaving any earlier file untouched.
void write_calibration(const std::filesystem::path& path, const Calibration& calibration);

}  // namespace pantilt::io
