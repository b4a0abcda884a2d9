// Fit statistics on their own (src/calib/fit_statistics.hpp), on corners whose residuals are
// known: the chi-square of the inliers' whitened residuals, the per-frame and overall RMS,
// outliers against the residuals' robust scale (a noise model off by a factor does not change
// them; residuals far below the noise model have none), outlier frames, the reduced chi-square
// (a gross outlier does not inflate it) and the misfit diagnostics it gives.
#include <gtest/gtest.h>

#include <cmath>

#include "../../src/calib/fit_statistics.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::calib::detail {
namespace {

/// A rig at rest (angles zero: the model's prediction is the world corner itself), 10 frames of
/// a 7 x 10 board, each corner measured with isotropic noise of `noise_mm` against a noise
/// model of `model_mm`, and frame 3's first `bad` corners 50 noise sigmas off.
struct Case {
  Input input;
  WorldCorners world;
  std::vector<JointAngles> angles;
  PanTiltModel model;
};

Case make_case(double noise_mm, double model_mm, int bad, sim::Rng& rng) {
  Case c;
  c.input.noise.kind = NoiseModel::Kind::isotropic;
  c.input.noise.sigma_m = model_mm * 1e-3;
  c.model.camera.width = 640;
  c.model.camera.height = 480;
  for (int row = 0; row < 7; ++row) {
    for (int col = 0; col < 10; ++col) c.world[{0, row, col}] = Eigen::Vector3d(0.1 * col - 0.45, 0.1 * row - 0.3, 2.0);
  }
  for (int k = 0; k < 10; ++k) {
    Frame f;
    f.frame = k;
    int n = 0;
    for (const auto& [key, x] : c.world) {
      CornerMeasurement m;
      m.row = key[1];
      m.col = key[2];
      Eigen::Vector3d noise(sim::normal(rng, 1.0), sim::normal(rng, 1.0), sim::normal(rng, 1.0));
      if (k == 3 && n++ < bad) noise *= 50.0;
      m.camera_m = x + noise * noise_mm * 1e-3;
      f.corners.push_back(m);
    }
    c.input.frames.push_back(f);
    c.angles.push_back({0.0, 0.0});
  }
  return c;
}

TEST(FitStatistics, ChiSquareRmsAndOutliersOfKnownResiduals) {
  sim::Rng rng(51);
  Case c = make_case(1.0, 1.0, 0, rng);
  Result r;
  Options options;
  const InlierChiSquare inliers =
      residual_statistics(c.input, c.angles, c.model, c.world, options, CornerMetric3d(c.input.noise), r);
  const double chi_square = inliers.chi_square;
  EXPECT_EQ(inliers.rows, 2100);
  EXPECT_EQ(r.corners_used, 700);
  EXPECT_EQ(r.frames_used, 10);
  // 2100 whitened rows of unit variance: chi-square 2100 +- sqrt(2 * 2100), RMS sqrt(3) mm.
  EXPECT_NEAR(chi_square, 2100.0, 4 * std::sqrt(4200.0));
  EXPECT_NEAR(r.rms_residual_mm, std::sqrt(3.0), 0.1);
  EXPECT_EQ(r.outlier_corners, 0);  // 5 robust sigmas: once in millions of Gaussian corners
  double sum = 0.0;
  for (const FrameResidual& f : r.frames) sum += f.rms_mm * f.rms_mm * 70;
  EXPECT_NEAR(std::sqrt(sum / 700), r.rms_residual_mm, 1e-9);  // no outliers: the same corners
}

TEST(FitStatistics, OutliersCountAgainstTheRobustScaleWhateverTheNoiseModel) {
  for (const double model_mm : {1.0, 0.1, 10.0}) {
    sim::Rng rng(52);
    Case c = make_case(1.0, model_mm, 25, rng);
    Result r;
    const InlierChiSquare inliers =
        residual_statistics(c.input, c.angles, c.model, c.world, Options{}, CornerMetric3d(c.input.noise), r);
    // The 25 gross corners are outliers, whatever scale the noise model has; frame 3 has over
    // a quarter of its 70 corners among them. The chi-square is the other 675 corners'.
    EXPECT_EQ(inliers.rows, 3 * 675) << model_mm;
    EXPECT_NEAR(inliers.chi_square * model_mm * model_mm, 3 * 675, 4 * std::sqrt(2 * 3 * 675.0)) << model_mm;
    EXPECT_EQ(r.outlier_corners, 25) << model_mm;
    EXPECT_EQ(r.frames[3].outliers, 25) << model_mm;
    EXPECT_EQ(r.outlier_frames, 1) << model_mm;
  }
}

TEST(FitStatistics, TheSummaryTellsAMisfitAndOnlyAMisfit) {
  sim::Rng rng(53);
  // The noise model as it is: reduced chi-square about 1, no diagnostic, the covariance's scale
  // about 1.
  Case good = make_case(1.0, 1.0, 0, rng);
  FitTally tally;
  tally.parameters = 10;
  Result r;
  const CornerMetric3d metric(good.input.noise);
  const double factor = summarise_fit(good.input, good.angles, good.model, good.world, Options{}, metric, tally, r);
  EXPECT_NEAR(r.reduced_chi_square, 1.0, 0.1);
  EXPECT_NEAR(factor, r.reduced_chi_square, 1e-12);
  EXPECT_TRUE(r.diagnostics.empty());
  // A noise model 10 times too small: a misfit of about 10 times the noise model.
  Case tight = make_case(1.0, 0.1, 0, rng);
  Result t;
  const CornerMetric3d tight_metric(tight.input.noise);
  summarise_fit(tight.input, tight.angles, tight.model, tight.world, Options{}, tight_metric, tally, t);
  ASSERT_EQ(t.diagnostics.size(), 1u);
  EXPECT_EQ(t.diagnostics[0].code, Diagnostic::Code::misfit);
  EXPECT_NEAR(t.diagnostics[0].ratio, 10.0, 0.5);
  EXPECT_EQ(t.warnings.size(), 1u);
  // Scaling off (scale_by_residuals false): the covariance is the noise model's alone.
  Options fixed;
  fixed.scale_by_residuals = false;
  Result u;
  EXPECT_EQ(summarise_fit(tight.input, tight.angles, tight.model, tight.world, fixed, tight_metric, tally, u), 1.0);
  // A gross outlier (one corner 50 noise sigmas off) is left out of the chi-square: no misfit,
  // the covariance's scale still about 1.
  Case one_off = make_case(1.0, 1.0, 1, rng);
  Result o;
  const double one_off_factor =
      summarise_fit(one_off.input, one_off.angles, one_off.model, one_off.world, Options{}, metric, tally, o);
  EXPECT_EQ(o.outlier_corners, 1);
  EXPECT_NEAR(one_off_factor, 1.0, 0.1);
  EXPECT_TRUE(o.diagnostics.empty());
}

TEST(FitStatistics, ResidualsFarBelowTheNoiseModelHaveNoOutliers) {
  sim::Rng rng(55);
  // Noise-free corners (a thousandth of the noise model: rounding, a learned model at its floor)
  // whose tiny residuals still have a structure: none is an outlier, no frame is.
  Case c = make_case(1e-3, 1.0, 0, rng);
  for (int i = 0; i < 30; ++i) c.input.frames[2].corners[std::size_t(i)].camera_m.z() += 2e-5;
  FitTally tally;
  tally.parameters = 10;
  Result r;
  summarise_fit(c.input, c.angles, c.model, c.world, Options{}, CornerMetric3d(c.input.noise), tally, r);
  EXPECT_EQ(r.outlier_corners, 0);
  EXPECT_EQ(r.outlier_frames, 0);
  EXPECT_TRUE(r.diagnostics.empty());
}

TEST(FitStatistics, ManyFramesOfOutliersAreASystematicMisfit) {
  sim::Rng rng(54);
  Case c = make_case(1.0, 1.0, 0, rng);
  // Three of ten frames shifted by 20 noise sigmas on their first 30 corners.
  for (const int k : {1, 4, 7}) {
    for (int i = 0; i < 30; ++i) c.input.frames[std::size_t(k)].corners[std::size_t(i)].camera_m.z() += 0.02;
  }
  FitTally tally;
  tally.parameters = 10;
  Result r;
  summarise_fit(c.input, c.angles, c.model, c.world, Options{}, CornerMetric3d(c.input.noise), tally, r);
  EXPECT_EQ(r.outlier_frames, 3);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  EXPECT_EQ(r.diagnostics[0].code, Diagnostic::Code::misfit_frames);
  EXPECT_EQ(r.diagnostics[0].count, 3);
  EXPECT_EQ(r.diagnostics[0].of, 10);
}

}  // namespace
}  // namespace pantilt::calib::detail
