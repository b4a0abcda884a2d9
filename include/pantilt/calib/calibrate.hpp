/// @file calibrate.hpp
/// Calibration of both rotation axes (direction and position) and both servo maps from a
/// checkerboard sweep (the paper's section 3.1, and beyond it; docs/calibration.md).
///
/// Input: frames with the commanded pulses and the 3D corners (row, col) in that frame's
/// camera frame. The first frame with both rest pulses is the world. The board may have been
/// placed at several stations (Frame::station; station 0 holds the rest frame): each has its
/// own unknown pose, and a station seen only away from rest is tied to the others through the
/// pan servo's map where their pulses overlap (a station whose pulses overlap no other's, for
/// either servo, is refused; the rigid, refined and bundle methods take stations). Methods:
///  - linear: the paper exactly: per sweep the plane fit of its Eq. 6 (|n| = 1, the offsets
///    d, d_h, d_w eliminated, n the smallest eigenvector) and the circle fit of Eq. 7
///    (linearised, centre constrained to the plane of corner (0, 0)); servo maps nominal.
///  - joint: per sweep a Ceres fit of the same parameters with geometric residuals
///    (out-of-plane distance; in-plane radius error), started from linear.
///  - rigid (default): every corner of a frame turned by the same angle about the same line,
///    the board rigid: the axis on ceres::LineManifold, an angle per servo move, the world
///    positions of the corners; residuals whitened by each corner's noise model. Both axes
///    and all frames (pan-only, tilt-only, mixed) together through the full model, tilt then
///    pan. Then each servo's map (gain at rest; backlash when the sweep ran both ways; a
///    curve where the moves show one, Options::servo_curves) from the recovered angles
///    against the commanded pulses.
///  - refined: rigid, then the final refinement of both axes and both servo maps (gain,
///    backlash and curve as rigid chose them) together with the corners over every frame,
///    each angle from its servo's map as aiming uses it, instead of a free angle per move.
///  - bundle: rigid, then the fit of what the camera measured, the corners' pixels: the
///    board's pose at rest, both axes, an angle per servo move and (Options::intrinsics) the
///    camera, the board's corners from its geometry; residuals in pixels whitened by the
///    detector's noise and, on RGB-D, each corner's measured depth against the model's,
///    whitened by the depth noise. Then the servo maps from the angles, as rigid. Needs every
///    corner's pixel (datasets with images).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/core/nominal_rig.hpp"
#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::calib {

/// The learned noise model's parts, each a standard deviation (the fit estimates their
/// squares, the variance components): a corner's lateral variance, across its viewing ray,
/// is (lateral_px z / fx)^2 + lateral_m^2 (the detector's pixel noise, and a metric part), and
/// its depth variance, along the optical axis, depth_m^2 + (depth_per_m2 z^2)^2 (a constant
/// part, and one growing as z^2: structured light, stereo). Together they cover a
/// time-of-flight sensor's curve, a constant axial noise, a z^2 law and isotropic noise.
struct NoiseComponents {
  double lateral_px = 0.1;
  double lateral_m = 0.0;
  double depth_m = 1.5e-3;
  double depth_per_m2 = 0.0;
};

/// How a corner's 3D position is uncertain.
struct NoiseModel {
  /// isotropic and rgbd are fixed; learned is estimated from the fit's own residuals (variance
  /// component estimation, started from `learned`'s values), for 3D corners without their
  /// own covariances.
  enum class Kind { isotropic, rgbd, learned };
  Kind kind = Kind::rgbd;
  /// isotropic: sigma of each coordinate.
  double sigma_m = 1e-3;
  /// rgbd: lateral sigma from the corner detector (px, with the camera's fx), and the axial
  /// depth sigma 1.5 - 0.5 z + 0.3 z^2 mm of a time-of-flight camera along the viewing ray.
  double pixel_sigma_px = 0.1;
  double fx_px = 1000.0;
  NoiseComponents learned;
  /// The sigma of a depth reading at `z_m` along the optical axis: rgbd's axial formula,
  /// learned's components, or isotropic's sigma.
  double depth_sigma_m(double z_m) const {
    switch (kind) {
      case Kind::isotropic: return sigma_m;
      case Kind::learned: return std::hypot(learned.depth_m, learned.depth_per_m2 * z_m * z_m);
      case Kind::rgbd: break;
    }
    return (1.5 - 0.5 * z_m + 0.3 * z_m * z_m) * 1e-3;
  }
  /// The lateral sigma (m) at depth `z_m`, across the viewing ray.
  double lateral_sigma_m(double z_m) const {
    switch (kind) {
      case Kind::isotropic: return sigma_m;
      case Kind::learned: return std::hypot(learned.lateral_px * z_m / fx_px, learned.lateral_m);
      case Kind::rgbd: break;
    }
    return pixel_sigma_px * z_m / fx_px;
  }
};
const char* to_string(NoiseModel::Kind kind);

/// A learned noise model as the fit ended: the components and their 1-sigma (each the
/// sigma of the standard deviation), and how many fits it took.
struct NoiseEstimate {
  NoiseComponents components;
  NoiseComponents sigma;
  int fits = 0;
};

struct CornerMeasurement {
  int row = 0;
  int col = 0;
  Eigen::Vector3d camera_m = Eigen::Vector3d::Zero();
  /// This corner's own covariance (m^2), e.g. from a PnP pose; zero: the input's NoiseModel.
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
  /// Where the detector found the corner in the image (px), which the bundle method fits; NaN
  /// when only the 3D corner is known (corners.csv).
  Eigen::Vector2d pixel = Eigen::Vector2d::Constant(std::numeric_limits<double>::quiet_NaN());
  /// The depth the sensor measured there (m, along the optical axis), which the bundle method
  /// fits next to the pixel; NaN without depth (RGB only, PnP).
  double depth_m = std::numeric_limits<double>::quiet_NaN();
  /// The pixel's own covariance (px^2), e.g. from the detector's structure
  /// (vision::corner_covariance); zero: the NoiseModel's pixel sigma on each axis.
  Eigen::Matrix2d pixel_covariance_px2 = Eigen::Matrix2d::Zero();
};

/// Frames are in capture order: a servo settles against the direction it arrived from
/// (backlash), so each frame's approach is read from the pulse commanded before it.
struct Frame {
  int frame = 0;  ///< the dataset's frame number, for messages
  double pan_us = 0.0;
  double tilt_us = 0.0;
  std::vector<CornerMeasurement> corners;
  /// When frames left out of the input (no board found) lie between this frame and the one
  /// before it and moved a servo: the pulse that servo was commanded to just before it moved
  /// to this frame's pulse. The move then starts here, arriving from that pulse. Empty: the
  /// servo arrived from the previous frame's pulse, or did not move.
  std::optional<double> pan_from_us;
  std::optional<double> tilt_from_us;
  /// Which placement of the board this frame sees (0: the rest frame's). Each station's board
  /// has its own unknown pose; the axes, the servo maps and the camera are shared.
  int station = 0;
};

struct Input {
  /// The board, the nominal servo maps (rest pulses define the world; gains are the
  /// datasheet's; their limits are carried into the calibration) and the camera (carried into
  /// the calibration file).
  NominalRig rig;
  NoiseModel noise;
  std::vector<Frame> frames;
};

enum class Method { linear, joint, rigid, refined, bundle };
const char* to_string(Method method);
Method method_from_string(const std::string& name);  ///< throws InputError

/// The bundle method's camera: held at the input's intrinsics, or refined with everything else
/// (fx, fy, cx, cy, k1, k2, p1, p2; k3 too with refine_k3).
enum class Intrinsics { fixed, refine };

struct Options {
  Method method = Method::rigid;
  Intrinsics intrinsics = Intrinsics::fixed;
  bool refine_k3 = false;
  /// rigid, refined, bundle: let the servo maps bend (a curve of up to 4 terms where the
  /// moves carry them, chosen by AICc: calibration.md); off, every map is a line.
  bool servo_curves = true;
  /// Cauchy loss on the whitened residuals (scale 3 sigma); 0 switches it off.
  double robust_scale_sigma = 3.0;
  /// A corner whose whitened residual exceeds this is counted as an outlier.
  double outlier_threshold_sigma = 5.0;
  int max_iterations = 100;
  /// Scale the covariance by the reduced chi-square of the whitened residuals (robust to a
  /// noise model that is right up to a factor). Off: the sigmas follow from the noise model
  /// alone; on noise-free input at the truth that is the Cramer-Rao bound.
  bool scale_by_residuals = true;
  /// NoiseModel::Kind::learned: estimate its components from the residuals; off, the corners
  /// are weighed by its components as given (a sensor whose noise is known).
  bool learn_noise = true;
};

/// 1-sigma uncertainties of one joint.
struct JointUncertainty {
  double direction_deg = 0.0;
  double point_mm = 0.0;   ///< of the canonical point
  double gain_pct = 0.0;   ///< of the gain, relative
  /// A bending map's largest departure from its tangent at rest over the calibrated range
  /// (ServoMap::bend_extreme), signed, and its 1-sigma; 0 for a straight map.
  double bend_deg = 0.0;
  double bend_sigma_deg = 0.0;
};

/// 1-sigma uncertainties of the camera's intrinsics (bundle with refined intrinsics).
struct CameraUncertainty {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3 (0 when held)
};

struct FrameResidual {
  int frame = 0;
  double rms_mm = 0.0;
  int outliers = 0;
  std::vector<double> corner_mm;  ///< each corner's residual |measured - model|, mm
  /// Each of those corners where it was measured (camera frame, m) and its residual there
  /// (measured - model, m): for the report's residuals along and across the viewing ray.
  std::vector<Eigen::Vector3d> corner_camera_m;
  std::vector<Eigen::Vector3d> corner_error_m;
  /// Each corner in the image: where it was seen (its pixel; without one, the projection of
  /// its 3D position), and that less the model's projection (px).
  std::vector<Eigen::Vector2d> corner_seen_px;
  std::vector<Eigen::Vector2d> corner_residual_px;
};

/// One servo move as the fit recovered it, against the servo's fitted map (rigid, refined,
/// bundle): for the report's servo plots, and to see whether a straight map fits.
struct ServoSample {
  double pulse_us = 0.0;
  double approach = 0.0;  ///< +1 from below, -1 from above
  int station = 0;
  double angle_rad = 0.0;     ///< recovered (a station's pan offset added back)
  double residual_rad = 0.0;  ///< recovered less the fitted map
};

struct Result {
  /// The servo maps carry the estimated backlash (0 when every move came from one side, and
  /// for linear and joint).
  PanTiltModel model;
  JointUncertainty pan;
  JointUncertainty tilt;
  Method method = Method::rigid;
  int frames_used = 0;
  int corners_used = 0;
  int outlier_corners = 0;
  int outlier_frames = 0;  ///< frames with more than a quarter of their corners outliers
  double rms_residual_mm = 0.0;
  /// bundle: the RMS of the corners' pixel residuals (px); 0 for the 3D-corner methods.
  double rms_residual_px = 0.0;
  /// bundle with refined intrinsics: their 1-sigma.
  std::optional<CameraUncertainty> camera;
  /// rigid, refined, bundle: the whitened residuals' chi-square over their degrees of freedom
  /// at the solution; about 1 when the model and the noise model fit the data.
  double reduced_chi_square = 0.0;
  /// The noise model the corners were weighed by (the input's kind); learned: as estimated.
  NoiseModel::Kind noise = NoiseModel::Kind::rgbd;
  std::optional<NoiseEstimate> learned_noise;
  /// What the data say against the input, for the user (e.g. intrinsics that do not fit).
  std::vector<std::string> warnings;
  std::vector<FrameResidual> frames;
  /// Each servo's moves (pan, tilt), in move order; empty for linear and joint.
  std::array<std::vector<ServoSample>, 2> servo_samples;
  int iterations = 0;
};

/// The noise model the fit weighed the corners by, as the calibration file names it: "own
/// covariances" when the corners carry theirs (PnP) and the method fits 3D corners, else the
/// kind's name (the bundle method fits the pixels and depths).
std::string noise_name(const Input& input, const Result& result);

/// Throws InputError for input that cannot give a trustworthy calibration (the list is the
/// file comment of src/calib/validate.cpp), and Error when the fit did not converge.
Result calibrate(const Input& input, const Options& options = {});

}  // namespace pantilt::calib
