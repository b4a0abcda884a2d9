// Noise learning's loop on its own (src/calib/noise_learning.hpp), around a stand-in fit whose
// residual rows are drawn with known variance components: it recovers them, stops once the
// rows' variances move by under 5 % (after the second fit, as a rule), at the latest after 4
// fits, and at once when the refit cannot be made; the components never go below their floor.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../../src/calib/noise_learning.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::calib::detail {
namespace {

/// A fit as the loop sees it: its rows. Each row's variance is q . theta for the true theta,
/// (lateral px^2 at a lateral weight, depth m^2 at a depth weight); the squared residuals are
/// drawn from it. Leverages are 0 (many rows per parameter).
struct StandInFit {
  std::vector<ComponentRow> component_rows;
};

StandInFit rows_with(const Variances& truth, sim::Rng& rng, int count = 4000) {
  StandInFit fit;
  for (int i = 0; i < count; ++i) {
    ComponentRow row;
    const double z = sim::uniform(rng, 0.5, 3.0);
    row.q = i % 2 == 0 ? Variances{std::pow(z / 1000.0, 2), 1.0, 0.0, 0.0} : Variances{0.0, 0.0, 1.0, std::pow(z, 4)};
    double variance = 0.0;
    for (std::size_t k = 0; k < 4; ++k) variance += row.q[k] * truth[k];
    row.squared = std::pow(sim::normal(rng, std::sqrt(variance)), 2);
    fit.component_rows.push_back(row);
  }
  return fit;
}

const Variances kTruth{std::pow(0.08, 2), std::pow(0.2e-3, 2), std::pow(1.0e-3, 2), std::pow(0.4e-3, 2)};
const Variances kStart{std::pow(0.5, 2), std::pow(1e-3, 2), std::pow(3e-3, 2), std::pow(1e-3, 2)};

Variances floor_of(const Variances& start) {
  Variances floor = start;
  for (double& v : floor) v *= 1e-4;
  return floor;
}

TEST(NoiseLearning, RecoversTheComponentsAndStopsOnceTheyHold) {
  sim::Rng rng(41);
  StandInFit fit = rows_with(kTruth, rng);
  int refits = 0;
  // Rows that do not depend on the weights (a linear fit): the second estimate equals the first,
  // so the loop stops after two fits.
  const NoiseEstimate estimate = learn_components(fit, kStart, floor_of(kStart), [&](const NoiseComponents&, StandInFit&) {
    ++refits;
    return true;
  });
  EXPECT_EQ(estimate.fits, 2);
  EXPECT_EQ(refits, 1);
  EXPECT_NEAR(estimate.components.lateral_px, 0.08, 0.08 * 0.1);
  EXPECT_NEAR(estimate.components.depth_m, 1.0e-3, 1.0e-3 * 0.1);
  EXPECT_NEAR(estimate.components.depth_per_m2, 0.4e-3, 0.4e-3 * 0.15);
  // Each estimate's sigma is honest for its spread: within a few sigmas of the truth.
  EXPECT_LT(std::abs(estimate.components.lateral_px - 0.08), 4 * estimate.sigma.lateral_px);
  EXPECT_LT(std::abs(estimate.components.depth_m - 1.0e-3), 4 * estimate.sigma.depth_m);
}

TEST(NoiseLearning, StopsAfterFourFitsWhenTheRowsKeepMoving) {
  sim::Rng rng(42);
  StandInFit fit = rows_with(kTruth, rng);
  int refits = 0;
  // A refit whose residuals double each time: the estimate never settles.
  const NoiseEstimate estimate = learn_components(fit, kStart, floor_of(kStart), [&](const NoiseComponents&, StandInFit& last) {
    ++refits;
    for (ComponentRow& row : last.component_rows) row.squared *= 4.0;
    return true;
  });
  EXPECT_EQ(estimate.fits, kMostNoiseFits);
  EXPECT_EQ(refits, kMostNoiseFits - 1);
}

TEST(NoiseLearning, StopsAtOnceWhenTheRefitCannotBeMade) {
  sim::Rng rng(43);
  StandInFit fit = rows_with(kTruth, rng);
  const NoiseEstimate estimate =
      learn_components(fit, kStart, floor_of(kStart), [&](const NoiseComponents&, StandInFit&) { return false; });
  EXPECT_EQ(estimate.fits, 1);
}

TEST(NoiseLearning, NoComponentGoesBelowItsFloor) {
  sim::Rng rng(44);
  // Noise-free rows: every component would go to zero.
  StandInFit fit = rows_with(Variances{0.0, 0.0, 0.0, 0.0}, rng);
  const Variances floor = floor_of(kStart);
  const NoiseEstimate estimate = learn_components(fit, kStart, floor, [](const NoiseComponents&, StandInFit&) { return true; });
  EXPECT_GE(estimate.components.lateral_px, std::sqrt(floor[0]) * (1 - 1e-12));
  EXPECT_GE(estimate.components.depth_m, std::sqrt(floor[2]) * (1 - 1e-12));
}

}  // namespace
}  // namespace pantilt::calib::detail
