// What a misfit is due to (not installed). A bundle fit that does not fit its own data (its
// learned pixel noise beyond what the images' noise predicts and a detector's systematic error
// can add, or its residuals far beyond a given noise model) holds something wrong: each held
// quantity (the camera's intrinsics when held, k3, the board's square size) is freed in turn
// and the fit redone from its solution, with its noise as it was; the one that takes up most of
// the residuals, if it takes up at least half of them, is named with the value the data give
// it. On RGB-D, the board's squares as the depth images measure them are told beside a square
// size named.
#pragma once

#include <optional>

#include "bundle_fit.hpp"
#include "pantilt/calib/calibrate.hpp"

namespace pantilt::calib::detail {

/// The learned pixel noise (px) beyond which a fit is a misfit: this many times what the
/// images' noise predicts for the corners, and this much more (a detector's systematic error:
/// blur, sampling, the lens' fine structure; rendered images show 2.2 times their prediction,
/// 0.01 px more).
constexpr double kImageNoiseFactor = 4.0;
constexpr double kDetectorAllowance_px = 0.2;
/// The share of the residuals a freed quantity must take up to be named.
constexpr double kCulpritShare = 0.5;
/// The share of the residuals a held quantity's score test says it would take up, beyond its
/// chi-square limit (p < 0.001), that makes the fit a misfit to look into.
constexpr double kHeldShare = 0.25;

/// The misfit of a learned pixel noise against the images' prediction, when beyond the bound.
std::optional<Diagnostic> noise_beyond_images(double learned_px, double predicted_px);

/// The held quantity the final bundle fit's misfit is due to, if any (culprit.hpp's header).
std::optional<Diagnostic> find_culprit(const Input& input, const SweepSplit& sweeps, const Options& options,
                                       const RigidFit& rigid, const NoiseModel& noise, const BundleFit& final_fit);

/// The board's square (m) as the depth images measure it, with its 1-sigma: each RGB-D frame's
/// corners (from depth) matched to the board's grid with a scale (Umeyama), the median over
/// frames; none without depths.
std::optional<std::pair<double, double>> square_from_depth(const Input& input);

}  // namespace pantilt::calib::detail
