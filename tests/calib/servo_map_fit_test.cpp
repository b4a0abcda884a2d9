// The servo-map fit on its own (src/calib/servo_map_fit.hpp), on synthetic moves whose angles a
// fit would have recovered with a known noise: the form chosen (a line for a straight servo, a
// curve for one that bends), the gain and its sigma against the truth, the backlash, and the
// off-map rule (a mistyped pulse left out and named; a clean sweep and a bend at the ends
// leave none out).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "../../src/calib/servo_map_fit.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/sim/random.hpp"

namespace pantilt::calib::detail {
namespace {

constexpr double kRest = 1500.0;
constexpr double kGain = 0.0016;  // rad/us

/// A servo's true map: the line, and a bend of `bend_deg` at the sweep's ends (an S-shape).
double true_angle(double pulse_us, double bend_deg) {
  const double x = (pulse_us - kRest) / 400.0;
  return kGain * (pulse_us - kRest) + deg_to_rad(bend_deg) * (x * x * x - 0.3 * x * x);
}

struct Sweep {
  Moves moves;
  AngleCovariance covariance;
};

/// The rest move, then a sweep out and back over 1100..1900 us (so the backlash shows): each
/// move's angle the true map's, plus the backlash's half against the approach, plus noise of
/// `sigma_rad` (what the fit's angles would carry), whose variance the covariance states.
Sweep sweep(sim::Rng& rng, double bend_deg, double sigma_rad, double backlash_us, int steps = 30) {
  Sweep s;
  Move rest;
  rest.pulse_us = kRest;
  rest.fixed = true;
  s.moves.moves.push_back(rest);
  std::vector<double> pulses;
  for (int i = 0; i <= steps; ++i) pulses.push_back(1100.0 + 800.0 * i / steps);
  for (int i = steps - 1; i >= 0; --i) pulses.push_back(1100.0 + 800.0 * i / steps + 400.0 / steps);
  double from = kRest;
  for (const double pulse : pulses) {
    Move m;
    m.pulse_us = pulse;
    m.approach = pulse > from ? 1.0 : -1.0;
    m.angle_rad = true_angle(pulse - m.approach * backlash_us / 2, bend_deg) + sim::normal(rng, sigma_rad);
    m.frame = int(s.moves.moves.size());
    s.moves.moves.push_back(m);
    from = pulse;
  }
  for (std::size_t i = 0; i < s.moves.moves.size(); ++i) s.moves.of_frame.push_back(int(i));
  const Eigen::Index free = Eigen::Index(s.moves.moves.size()) - 1;
  s.covariance.variances = Eigen::VectorXd::Constant(free, sigma_rad * sigma_rad);
  s.covariance.quadratic = [sigma_rad](const Eigen::MatrixXd& a) -> Eigen::MatrixXd {
    return sigma_rad * sigma_rad * a.transpose() * a;
  };
  return s;
}

ServoFit fit(Sweep& s, bool curves = true) {
  CurveRule rule;
  rule.curves = curves;
  return fit_servo(s.moves, kRest, s.covariance, 0, 1.0, rule);
}

TEST(ServoMapFit, AStraightServoMostlyGetsALineAndItsGainWithinItsSigma) {
  sim::Rng rng(31);
  int curves = 0;
  double z_squares = 0.0;
  constexpr int kTrials = 100;
  for (int trial = 0; trial < kTrials; ++trial) {
    Sweep s = sweep(rng, 0.0, deg_to_rad(0.01), 3.0);
    const ServoFit f = fit(s);
    curves += !f.curve.empty();
    z_squares += std::pow((f.gain - kGain) / f.gain_sigma, 2);
    EXPECT_TRUE(f.off_map.empty());
    EXPECT_NEAR(f.backlash_us, 3.0, 0.5);
  }
  // AICc picks a curve by chance on a straight servo about one time in six: measured here so
  // that a change to the rule shows (issue 28 asks for at most 5 %).
  EXPECT_LT(curves, kTrials / 3) << curves << " curves";
  std::printf("straight servo: a curve chosen on %d of %d sweeps\n", curves, kTrials);
  // The gain's sigma is honest: its standardised errors have about unit variance.
  EXPECT_NEAR(std::sqrt(z_squares / kTrials), 1.0, 0.3);
}

TEST(ServoMapFit, TheSweepsOwnBendsAreMeasuredWhateverTheMapWithHonestSigmas) {
  // The true map's terms of degree 3 and 2 are bend_deg and -0.3 bend_deg at the sweep's
  // farthest pulse (400 us from rest): the sweep's bends are them within 3 of their sigmas,
  // the same whether the map may bend or is held to a line (held, its scatter takes up the bend
  // the line leaves, so the sigmas are no smaller).
  sim::Rng rng(33);
  for (int trial = 0; trial < 20; ++trial) {
    Sweep s = sweep(rng, 0.1, deg_to_rad(0.01), 0.0);
    Sweep line = s;
    const SweepBends bending = fit(s).sweep_bends, straight = fit(line, false).sweep_bends;
    EXPECT_NEAR(rad_to_deg(bending.s_bend_rad), 0.1, 3 * rad_to_deg(bending.s_bend_sigma_rad)) << "trial " << trial;
    EXPECT_NEAR(rad_to_deg(bending.bow_rad), -0.03, 3 * rad_to_deg(bending.bow_sigma_rad)) << "trial " << trial;
    EXPECT_NEAR(straight.s_bend_rad, bending.s_bend_rad, 1e-12) << "trial " << trial;
    EXPECT_GE(straight.s_bend_sigma_rad, bending.s_bend_sigma_rad) << "trial " << trial;
  }
  // On a straight servo each is its noise: over 400 sweeps (backlash 3 us) their standardised
  // values have unit RMS within 10 % (a sigma 30 % short would make the prediction's S-bend,
  // its square less its variance, show in a third more of them).
  double bow_squares = 0.0, s_squares = 0.0;
  constexpr int kStraight = 400;
  for (int trial = 0; trial < kStraight; ++trial) {
    Sweep s = sweep(rng, 0.0, deg_to_rad(0.01), 3.0);
    const SweepBends b = fit(s).sweep_bends;
    bow_squares += std::pow(b.bow_rad / b.bow_sigma_rad, 2);
    s_squares += std::pow(b.s_bend_rad / b.s_bend_sigma_rad, 2);
  }
  EXPECT_NEAR(std::sqrt(bow_squares / kStraight), 1.0, 0.1);
  EXPECT_NEAR(std::sqrt(s_squares / kStraight), 1.0, 0.1);
  std::printf("straight servo: the sweep's bow and S-bend at %.2f and %.2f of their sigmas (RMS)\n",
              std::sqrt(bow_squares / kStraight), std::sqrt(s_squares / kStraight));
}

TEST(ServoMapFit, ABendingServoGetsACurveThatFollowsItsBend) {
  sim::Rng rng(32);
  for (int trial = 0; trial < 20; ++trial) {
    Sweep s = sweep(rng, 1.5, deg_to_rad(0.01), 0.0);
    const ServoFit f = fit(s);
    ASSERT_FALSE(f.curve.empty());
    const ServoMap map = ServoMap(kRest, f.gain, 500, 2500).with_calibrated_range(1100, 1900).with_curve(f.curve);
    double worst = 0.0;
    for (double pulse = 1100; pulse <= 1900; pulse += 10) worst = std::max(worst, std::abs(map.angle_rad(pulse) - true_angle(pulse, 1.5)));
    // The map's prediction over the sweep has a sigma of sqrt(h) times the angles' 0.01 deg (h,
    // the leverage, up to about 0.3 at the ends for 4 parameters over 61 moves): its worst over
    // the sweep within 5 of those. Held to a line, the same moves miss by the bend itself.
    EXPECT_LT(rad_to_deg(worst), 5 * std::sqrt(0.3) * 0.01) << "trial " << trial;
    Sweep line = s;
    const ServoFit straight = fit(line, false);
    EXPECT_TRUE(straight.curve.empty());
    const ServoMap line_map(kRest, straight.gain, 500, 2500);
    double line_worst = 0.0;
    for (double pulse = 1100; pulse <= 1900; pulse += 10) {
      line_worst = std::max(line_worst, std::abs(line_map.angle_rad(pulse) - true_angle(pulse, 1.5)));
    }
    EXPECT_GT(rad_to_deg(line_worst), 0.3);
  }
}

TEST(ServoMapFit, AMistypedPulseIsLeftOutAndNamedAndACleanSweepLeavesNoneOut) {
  sim::Rng rng(33);
  for (int trial = 0; trial < 20; ++trial) {
    Sweep clean = sweep(rng, trial % 2 == 0 ? 0.0 : 1.0, deg_to_rad(0.01), 3.0);
    Sweep typo = clean;
    // Move 20's pulse recorded 60 us off what the servo was sent.
    Move& wrong = typo.moves.moves[20];
    wrong.pulse_us += 60.0;
    const ServoFit a = fit(clean);
    const ServoFit b = fit(typo);
    EXPECT_TRUE(a.off_map.empty()) << "trial " << trial;
    ASSERT_EQ(b.off_map.size(), 1u) << "trial " << trial;
    EXPECT_EQ(b.off_map[0].frame, wrong.frame);
    EXPECT_GT(std::abs(b.off_map[0].miss_rad) / b.off_map[0].scale_rad, kOffMapScatters);
    EXPECT_TRUE(typo.moves.moves[20].off_map);
    // Without it, the gain is the clean sweep's.
    EXPECT_NEAR(b.gain, a.gain, 3 * a.gain_sigma);
    EXPECT_FALSE(b.still_off_map);
  }
}

TEST(ServoMapFit, SeveralIsolatedMistypedPulsesAreEachLeftOut) {
  sim::Rng rng(34);
  Sweep s = sweep(rng, 0.5, deg_to_rad(0.01), 3.0);
  // Three pulses recorded wrongly, far apart: each is left out, named by its frame. (Many wrong
  // pulses mask each other: a third of the moves off by 40-70 us leaves none out, the map pulled
  // towards them; issue 28's map misfit is what tells that.)
  for (const std::size_t i : {7u, 29u, 50u}) s.moves.moves[i].pulse_us -= 80.0;
  const ServoFit f = fit(s);
  ASSERT_EQ(f.off_map.size(), 3u);
  EXPECT_EQ(f.off_map[0].frame, 7);
  EXPECT_EQ(f.off_map[1].frame, 29);
  EXPECT_EQ(f.off_map[2].frame, 50);
  EXPECT_FALSE(f.still_off_map);
}

}  // namespace
}  // namespace pantilt::calib::detail
