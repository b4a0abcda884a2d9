/// @file input.hpp
/// What the calibrator is given (calib::Input): the nominal rig, the corners' noise model and
/// the frames in capture order, each with its commanded pulses and its measured corners (3D,
/// and where known their pixels, depths and covariances).
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <vector>

#include "pantilt/calib/noise_model.hpp"
#include "pantilt/core/nominal_rig.hpp"

namespace pantilt::calib {

/// The least each servo's sweep must hold for its axis to be observable (checked before any
/// fit): frames with the other servo at rest, and the span of their nominal angles.
inline constexpr int kMinSweepFrames = 5;
inline constexpr double kMinSweepSpan_deg = 10.0;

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
  /// (vision::fit_corner's); zero: the NoiseModel's pixel sigma on each axis.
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
  /// The pixel noise the images themselves predict for the corners (px, RMS over them: their
  /// grey-level noise through the detector's equations, vision::DatasetCorners'), which the
  /// noise a fit learns may not far exceed without a misfit; NaN when unknown (corners.csv,
  /// a detector without covariances).
  double image_pixel_sigma_px = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace pantilt::calib
