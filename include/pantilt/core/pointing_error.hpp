/// @file pointing_error.hpp
/// The 1-sigma pointing error an aim should expect, predicted from the calibration's own
/// uncertainty and the servos' settling scatter (docs/aiming.md, "Predicted error").
///
/// First order, the terms independent: each joint's angle is off by its settling scatter, by the
/// firmware's pulse step (the aim's pulse is rounded to it) and by its map's uncertainty at the
/// aimed pulse (the gain's, the bend's, and beyond the calibrated
/// range what the sweep could not tell: the beyond slope's error, the slope's change that the
/// map's own variation over the range and a hobby servo's bow weighed against the sweep's own
/// suggest, and the sweep's S-bend grown as the cube of the distance from rest, all growing with
/// the distance); each angle error
/// moves the target across the ray by the rig's own lever (the derivative of the target's camera
/// position); an axis direction off by s turns the camera by |angle| s, an axis point off by s
/// moves it by 2 |sin(angle / 2)| s; the camera's focal length and principal point turn the
/// chosen ray. The result is the root of the summed variances: the RMS of the 2D error across
/// the line of sight at the target (mm) and in the image (px).
#pragma once

#include <Eigen/Core>
#include <optional>

#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt {

/// What a sweep's moves tell of their servo's bend, whatever map was chosen for them (calib's
/// servo-map fit): the terms of degree 2 (a bow) and 3 (an S) of a map with both, fitted to the
/// same moves, each at the moves' farthest pulse from rest (rad, signed), with their 1-sigma;
/// all 0 where not measured (too few moves, a file from before 2026-12-22). Beyond the sweep a
/// bow grows as the square of the distance from rest, an S as its cube.
struct SweepBends {
  double bow_rad = 0.0;
  double bow_sigma_rad = 0.0;
  double s_bend_rad = 0.0;
  double s_bend_sigma_rad = 0.0;
};

/// 1-sigma uncertainties of one joint, as a calibration gives them.
struct JointSigma {
  double direction_rad = 0.0;  ///< of the axis direction (an angle)
  double point_m = 0.0;        ///< of the axis point (across the axis)
  double gain_rel = 0.0;       ///< of the gain, relative
  double bend_rad = 0.0;       ///< of a bending map's largest departure over the calibrated range
  double settle_rad = 0.0;     ///< the servo's own scatter about its map, move to move
  SweepBends sweep;            ///< what the sweep's moves tell of the bend beyond them
};

/// 1-sigma uncertainties of the camera's intrinsics (0 when given). With the intrinsics' full
/// covariance (fx, fy, cx, cy, k1, k2, p1, p2, k3 in OpenCV's order, px and unitless) the chosen
/// ray's uncertainty is the projection uncertainty at the pixel (projection_uncertainty.hpp:
/// distortion and correlations included); without it, from the focal length's and the
/// principal point's sigmas.
struct CameraSigma {
  double focal_px = 0.0;
  double principal_px = 0.0;
  std::optional<Eigen::Matrix<double, 9, 9>> covariance;
};

struct ModelUncertainty {
  JointSigma pan;
  JointSigma tilt;
  CameraSigma camera;
};

/// The sigmas from the units calibrations report them in (calib::JointUncertainty,
/// io::JointEstimate: deg, mm, %); a value that is not a number (not estimated) counts as 0.
JointSigma joint_sigma(double direction_deg, double point_mm, double gain_pct, double bend_sigma_deg, double settle_deg);
/// The same for the sweep's bends (calib::JointUncertainty::sweep_*, io::JointEstimate: deg).
SweepBends sweep_bends(double bow_deg, double bow_sigma_deg, double s_bend_deg, double s_bend_sigma_deg);
/// focal: the mean of fx's and fy's; principal: the RMS of cx's and cy's (px).
CameraSigma camera_sigma(double fx_px, double fy_px, double cx_px, double cy_px);

/// A servo map's 1-sigma angle error at `pulse_us` (rad): the gain's and the bend's inside the
/// calibrated range, growing beyond it (see the file comment). Without a calibrated range, the
/// gain's alone.
double map_angle_sigma_rad(const ServoMap& map, const JointSigma& sigma, double pulse_us);

struct PointingError {
  double sigma_mm = 0.0;  ///< across the line of sight at the target
  double sigma_px = 0.0;  ///< in the image, at the chosen pixel
};

/// The predicted error of an aim at (pan_rad, tilt_rad) reached by (pan_us, tilt_us), the target
/// at `range_m` along the ray through `pixel` (the model's camera).
PointingError predicted_pointing_error(const PanTiltModel& model, const ModelUncertainty& uncertainty, double pan_rad,
                                       double tilt_rad, double pan_us, double tilt_us, double range_m,
                                       const Eigen::Vector2d& pixel);

}  // namespace pantilt
