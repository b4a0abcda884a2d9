/// @file result.hpp
/// What a calibration gives back (calib::Result): the model, each joint's and the camera's
/// 1-sigma, the residuals per frame and their statistics, the servo moves against their maps,
/// the noise it weighed by, and its diagnostics; and the names of the methods that make one.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/calib/diagnostics.hpp"
#include "pantilt/calib/noise_model.hpp"
#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/pointing_error.hpp"
#include "pantilt/core/projection_uncertainty.hpp"

namespace pantilt::calib {

enum class Method { linear, joint, rigid, refined, bundle };
const char* to_string(Method method);
Method method_from_string(const std::string& name);  ///< throws InputError

/// 1-sigma uncertainties of one joint.
struct JointUncertainty {
  double direction_deg = 0.0;
  double point_mm = 0.0;   ///< of the canonical point
  double gain_pct = 0.0;   ///< of the gain, relative
  /// A bending map's largest departure from its tangent at rest over the calibrated range
  /// (ServoMap::bend_extreme), signed, and its 1-sigma; 0 for a straight map.
  double bend_deg = 0.0;
  double bend_sigma_deg = 0.0;
  /// The servo's own scatter about its map, move to move (deadband, jitter: the moves'
  /// residuals less the angles' estimation variance, at least the latter); rigid, refined and
  /// bundle; 0 for linear and joint.
  double settle_deg = 0.0;
  /// What the sweep's moves tell of the bend, whatever map was chosen (core SweepBends): the
  /// terms of degree 2 (a bow) and 3 (an S) of a map with both over the same moves, at their
  /// farthest pulse from rest (signed), and their 1-sigma; the predicted error beyond the sweep
  /// takes both (a bow grows as the square of the distance from rest, an S as its cube). Rigid,
  /// refined and bundle; 0 for linear and joint, and where under 3 moves are left beyond the
  /// map's parameters.
  double sweep_bow_deg = 0.0;
  double sweep_bow_sigma_deg = 0.0;
  double sweep_s_bend_deg = 0.0;
  double sweep_s_bend_sigma_deg = 0.0;
};

/// 1-sigma uncertainties of the camera's intrinsics (bundle with refined intrinsics).
/// What further board placements would make of a camera estimated from one placement,
/// predicted from the fit's own camera, rig and noise (pipeline::forecast_frames).
struct PlacementForecast {
  std::string placements;  ///< as pt_sim --placements takes them, e.g. "0.5:0,1:45,1:-45"
  int count = 0;           ///< how many placements that is
  int frames = 0;          ///< the frames they would add (each swept as the first)
  double projection_rms_px = 0.0;  ///< the projection uncertainty's RMS they would leave
  double point_mm = 0.0;           ///< the axes' points' 1-sigma (RMS of pan and tilt) they would leave
  double direction_deg = 0.0;      ///< the axes' directions' 1-sigma (RMS of pan and tilt) they would leave
};

/// What more diagonal poses (both servos off rest, towards the image's corners) would make of a
/// camera estimated from one placement, predicted as PlacementForecast is
/// (pipeline::forecast_frames).
struct DiagonalForecast {
  int poses = 0;   ///< the diagonal poses the forecast sweep has (live: pt_calibrate --mixed-frames)
  int frames = 0;  ///< the frames that adds to the sweep
  double projection_rms_px = 0.0;  ///< the projection uncertainty's RMS they would leave
  double point_mm = 0.0;           ///< the axes' points' 1-sigma (RMS of pan and tilt) they would leave
  double direction_deg = 0.0;      ///< the axes' directions' 1-sigma (RMS of pan and tilt) they would leave
};

struct CameraUncertainty {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  std::array<double, 5> distortion{};  ///< k1, k2, p1, p2, k3 (0 when held)
  /// Their covariance's effect on projecting a world point (projection_uncertainty.hpp), over a
  /// 33 x 19 grid of the image: the 1-sigma map, its RMS and its worst pixel.
  ProjectionUncertainty projection;
  /// The intrinsics' 9 x 9 covariance (OpenCV's order; rows and columns of held terms zero), the
  /// one behind the sigmas and the projection uncertainty.
  Eigen::Matrix<double, 9, 9> covariance = Eigen::Matrix<double, 9, 9>::Zero();
  /// Set by the pipeline when the camera came from one placement (calib leaves it empty).
  std::optional<PlacementForecast> with_placements;
  /// Likewise, of more diagonal poses at the same placement.
  std::optional<DiagonalForecast> with_diagonals;
};

struct FrameResidual {
  int frame = 0;
  double rms_mm = 0.0;
  int outliers = 0;
  /// An outlier frame: more than a quarter of its corners outliers (Result::outlier_frames).
  bool outlier_frame = false;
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

/// What freeing a held quantity would do, tested at the fit's solution (Rao's score test):
/// held quantities a misfit may be due to are named by it (Diagnostic::Code::held_quantity_off).
struct HeldTest {
  HeldQuantity quantity = HeldQuantity::focal_length;
  Servo servo = Servo::pan;  ///< rest_pulse: whose
  int dof = 1;
  /// chi-square(dof) when the held value is right: the residuals' fall freeing it would bring,
  /// over its variance as the frames' spread measures it (whatever the noise model).
  double statistic = 0.0;
  /// The share of the whitened residuals' sum of squares that fall would be (0 to 1).
  double explained = 0.0;
  /// The held values, and where one Gauss-Newton step of the freed quantity would take them,
  /// with its 1-sigma (as Diagnostic's `given`, `suggested`, `sigma`).
  std::vector<double> given;
  std::vector<double> suggested;
  std::vector<double> sigma;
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
  /// The RMS of the corners' 3D residuals (mm), outliers left out (they are counted above).
  double rms_residual_mm = 0.0;
  /// bundle: the RMS of the corners' pixel residuals (px); 0 for the 3D-corner methods.
  double rms_residual_px = 0.0;
  /// bundle with refined intrinsics: their 1-sigma.
  std::optional<CameraUncertainty> camera;
  /// bundle: the board at rest (station 0's) as the fit placed it in the world.
  std::optional<Eigen::Isometry3d> world_T_board;
  /// rigid, refined, bundle: the whitened residuals' chi-square over their degrees of freedom
  /// at the solution; about 1 when the model and the noise model fit the data.
  double reduced_chi_square = 0.0;
  /// The noise model the corners were weighed by (the input's kind); learned: as estimated.
  NoiseModel::Kind noise = NoiseModel::Kind::rgbd;
  std::optional<NoiseEstimate> learned_noise;
  /// What the data say against the input (e.g. intrinsics that do not fit), as data; and each
  /// one described (describe()) in `warnings`, in the same order.
  std::vector<Diagnostic> diagnostics;
  std::vector<std::string> warnings;
  /// Each held quantity's test at the solution: bundle, the camera's when held, k3 when not
  /// refined, the square size; rigid, refined and bundle, each servo's rest pulse.
  std::vector<HeldTest> held_tests;
  std::vector<FrameResidual> frames;
  /// Each servo's moves (pan, tilt), in move order; empty for linear and joint.
  std::array<std::vector<ServoSample>, 2> servo_samples;
  int iterations = 0;
};

/// Both axes' points' 1-sigma as one number: the RMS of pan's and tilt's (mm).
inline double point_sigma_mm(const Result& result) {
  return std::hypot(result.pan.point_mm, result.tilt.point_mm) / std::sqrt(2.0);
}

/// Both axes' directions' 1-sigma as one number: the RMS of pan's and tilt's (deg).
inline double direction_sigma_deg(const Result& result) {
  return std::hypot(result.pan.direction_deg, result.tilt.direction_deg) / std::sqrt(2.0);
}

/// The result's uncertainties as aiming predicts its error from them (AimOptions::uncertainty).
ModelUncertainty model_uncertainty(const Result& result);

}  // namespace pantilt::calib
