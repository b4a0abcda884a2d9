/// @file calibration_input.hpp
/// The calibrator's input (calib::Input) from what was measured: a dataset's corners, or a
/// simulated sweep. One rule picks the corners' noise model for both (noise_model): so
/// pt_calibrate, pt_eval, the live session, the tests and the benchmarks whiten alike.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/scenario.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::pipeline {

/// The corners' noise model: automatic follows how they were measured; rgbd and isotropic are
/// for users who know their sensor.
enum class NoiseChoice { automatic, rgbd, isotropic };
const char* to_string(NoiseChoice choice);                     ///< "auto", "rgbd", "isotropic"
NoiseChoice noise_choice_from_string(const std::string& name);  ///< throws InputError

struct NoiseSettings {
  NoiseChoice choice = NoiseChoice::automatic;
  /// The corner detector's noise (px): rgbd's lateral part, and the scale of PnP corners' own
  /// covariances.
  double pixel_sigma_px = 0.1;
  /// isotropic: each coordinate's sigma (mm).
  double sigma_mm = 1.0;
};

/// The rule: an explicit choice as given; automatic is the learned model (its components
/// estimated from the fit's residuals: calib::NoiseModel::Kind::learned), started from rgbd's
/// parts when the corners were measured from depth and from isotropic's otherwise (PnP
/// corners carry their own covariances, which take its place: their scale is the residuals').
/// fx_px scales the lateral part. Throws InputError for a sigma that is not positive.
calib::NoiseModel noise_model(const NoiseSettings& settings, bool corners_from_depth, double fx_px);

/// The calibrator's input from a dataset on disk: its nominal rig, and its frames in capture
/// order with these 3D corners (corners.csv's: no pixels, no covariances).
/// Frames without corners are left out, but not their servo moves: a kept frame whose servo
/// moved at a left-out one says where it arrived from (Frame::pan_from_us, tilt_from_us), for
/// the backlash.
calib::Input input_from_dataset(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners,
                                const calib::NoiseModel& noise);

/// The same from the corners found in the dataset's images: each with its pixel and the
/// pixel's covariance (when the detector gave them), its PnP covariance (RGB only), and on
/// RGB-D its depth, the z of its 3D position.
calib::Input input_from_dataset(const io::Dataset& dataset, const vision::DatasetCorners& found,
                                const calib::NoiseModel& noise);

/// Which corners of a simulated sweep: what the camera measures (render/measured_corners.hpp:
/// RGB-D depth, RGB only PnP; the noisy pixels), or the noise-free truth (3D and pixels).
enum class SweepCorners { measured, truth };

/// The calibrator's input from a simulated sweep, for tests, benchmarks and pt_eval: the
/// scenario's nominal rig, every frame (each servo arrives from the frame before; with depth,
/// each corner's measured depth), the noise model by the rule above with the sensor's detector noise (at least 0.01 px, so that a
/// noise-free sweep still whitens), and the pixel noise the images would predict (the
/// detector's, measured corners only).
calib::Input input_from_sweep(const sim::Scenario& scenario, const std::vector<sim::FrameObservation>& sweep,
                              SweepCorners corners = SweepCorners::measured);

/// The noise model that is the simulated sensor's own (its depth law and detector noise), as
/// a user who knows the sensor would give it: rgbd for Kinect's curve, isotropic for
/// isotropic noise, the learned model's components held (calib::Options::learn_noise off)
/// for the others. For comparing the learned model with the truth.
calib::NoiseModel sensor_noise_model(const sim::Scenario& scenario);

}  // namespace pantilt::pipeline
