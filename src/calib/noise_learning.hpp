// Noise learning (not installed): a fit weighed by the noise its own residuals show (variance
// component estimation, noise_components.hpp, around the rigid and the bundle fit), and the
// pixel noise of PnP corners from their poses' reprojection.
#pragma once

#include <optional>

#include "noise_components.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "rigid_fit.hpp"

namespace pantilt::calib::detail {

/// The rule that ends the loop: fits stop once the rows' variances move by under this between
/// two estimates (after the second fit), or after kMostNoiseFits.
constexpr double kNoiseChangeToStop = 0.05;
constexpr int kMostNoiseFits = 4;

/// Variance component estimation around a fit (a RigidFit or BundleFit, with its
/// component_rows): estimate the components from the fit's rows from `current` (none below
/// `floor`), fit again with them (`refit(components, fit)` replaces the fit; false: it could
/// not, keep the last), until the rows' variances move by under kNoiseChangeToStop (twice, as
/// a rule; at most kMostNoiseFits fits). Returns the last estimate; `fit` is the last fit,
/// weighed by the estimate before it.
template <typename Fit, typename Refit>
NoiseEstimate learn_components(Fit& fit, Variances current, const Variances& floor, Refit refit) {
  for (int fits = 1;; ++fits) {
    const ComponentEstimate next = estimate_components(fit.component_rows, current, floor);
    const double change = largest_variance_change(fit.component_rows, current, next.variances);
    current = next.variances;
    const NoiseEstimate estimate{components_of(current), component_sigmas(next), fits};
    if ((change < kNoiseChangeToStop && fits > 1) || fits == kMostNoiseFits || !refit(estimate.components, fit)) {
      return estimate;
    }
  }
}

/// The pixel noise of a dataset's PnP corners (own covariances and pixels): the pooled variance
/// of each frame's reprojection residuals (the corners' pixels against their PnP corner
/// projected), over 2 N - 6 degrees of freedom a frame of N corners (its pose took 6); none
/// without PnP corners. Its sigma is lambda / sqrt(2 dof).
std::optional<NoiseEstimate> pnp_pixel_noise(const Input& input);

/// The rigid fit with the noise model learned from its residuals (NoiseModel::Kind::learned):
/// fit, estimate the components from the fit's residual rows, fit again with them, until the
/// rows' variances move by under 5 % (twice, as a rule; at most 4 fits). `learned` is the
/// input with the components as estimated, `estimate` the estimate (none when nothing was
/// learned).
RigidFit rigid_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options,
                                  const RigidStart& start, Input& learned, std::optional<NoiseEstimate>& estimate);

/// The bundle fit with its own components learned (NoiseModel::Kind::learned) from its pixel
/// and depth rows, as rigid_with_learned_noise learns the 3D corners': from the detector's
/// given noise and the 3D corners' depth components (`input`'s), fit, estimate, fit again from
/// the solution. A pixel fit has no lateral noise in metres: the detector's is in pixels.
Result bundle_with_learned_noise(const Input& input, const SweepSplit& sweeps, const Options& options, const RigidFit& rigid);

}  // namespace pantilt::calib::detail
