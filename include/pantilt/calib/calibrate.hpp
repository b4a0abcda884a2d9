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
/// The input, the noise model, the result and its diagnostics have headers of their own,
/// which this one includes.
#pragma once

#include <functional>
#include <string>

#include "pantilt/calib/diagnostics.hpp"
#include "pantilt/calib/input.hpp"
#include "pantilt/calib/noise_model.hpp"
#include "pantilt/calib/result.hpp"

namespace pantilt::calib {

/// How a servo map's curve terms are chosen over its moves: the number of terms (0, a line, to
/// 4) with the least n ln(RSS / n) + penalty, the penalty being the corrected Akaike
/// criterion's (2 per parameter and its small-sample correction), the Bayesian one's (ln n per
/// parameter) or Options::curve_penalty per parameter; gated (the default): AICc's terms, but a
/// curve at all only when the line's AICc exceeds the best curve's by over
/// Options::curve_penalty (6.63: a chi-square of one degree of freedom exceeds it once in a
/// hundred). Over 100 straight servos' sweeps AICc chose a curve on 25 (its maps 1.11x the
/// line's error), BIC on 36, gated on 2 (1.02x); on bending servos over the whole working
/// range gated comes within 1.03x the oracle as AICc does, and from one board 1.77x where AICc
/// is 1.90x: bench_servo_maps, docs/benchmarks.md.
enum class CurveCriterion { aicc, bic, penalty, gated };

/// The bundle method's camera: held at the input's intrinsics, or refined with everything else
/// (fx, fy, cx, cy, k1, k2, p1, p2; k3 too with refine_k3).
enum class Intrinsics { fixed, refine };

struct Options {
  Method method = Method::rigid;
  Intrinsics intrinsics = Intrinsics::fixed;
  bool refine_k3 = false;
  /// rigid, refined, bundle: let the servo maps bend (a curve of up to 4 terms where the
  /// moves carry them, chosen by curve_criterion: calibration.md); off, every map is a line.
  bool servo_curves = true;
  CurveCriterion curve_criterion = CurveCriterion::gated;
  double curve_penalty = 6.63;
  /// Cauchy loss on the whitened residuals (scale 3 sigma); 0 switches it off.
  double robust_scale_sigma = 3.0;
  /// A corner whose whitened residual exceeds this is counted as an outlier.
  double outlier_threshold_sigma = 5.0;
  int max_iterations = 100;
  /// Asked at every solver iteration when set: true stops the calibration with
  /// pantilt::Cancelled (Python's Ctrl-C; a caller's stop button).
  std::function<bool()> cancelled;
  /// Scale the covariance by the reduced chi-square of the whitened residuals (robust to a
  /// noise model that is right up to a factor). Off: the sigmas follow from the noise model
  /// alone; on noise-free input at the truth that is the Cramer-Rao bound.
  bool scale_by_residuals = true;
  /// NoiseModel::Kind::learned: estimate its components from the residuals; off, the corners
  /// are weighed by its components as given (a sensor whose noise is known).
  bool learn_noise = true;
};

/// What the fit weighed the corners by: the corners' own covariances when they carry theirs
/// (PnP) and the method fits 3D corners, else the noise model's kind (the bundle method fits
/// the pixels and depths, never the corners' covariances).
NoiseWeighting noise_weighting(const Input& input, const Result& result);
/// to_string(noise_weighting()): the calibration file's name of it.
std::string noise_name(const Input& input, const Result& result);

/// Throws InputError for input that cannot give a trustworthy calibration (the list is the
/// file comment of src/calib/validate.cpp), and Error when the fit did not converge.
Result calibrate(const Input& input, const Options& options = {});

}  // namespace pantilt::calib
