// ServoMap: pulse <-> angle round trips, limits, quantisation to the firmware's 0.5 us step.
#include "pantilt/core/servo_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt {
namespace {

TEST(ServoMap, PulseAngleRoundTrip) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 1000; ++trial) {
    const ServoMap servo(sim::uniform(rng, 1000, 2000), deg_to_rad(sim::uniform(rng, 0.05, 0.2)),
                          sim::uniform(rng, 400, 1000), sim::uniform(rng, 2000, 2600));
    const double pulse = sim::uniform(rng, servo.min_us(), servo.max_us());
    EXPECT_NEAR(servo.pulse_us(servo.angle_rad(pulse)), pulse, 1e-9);
    EXPECT_DOUBLE_EQ(servo.angle_rad(servo.rest_us()), 0.0);
    EXPECT_LT(servo.min_rad(), 0.0);
    EXPECT_GT(servo.max_rad(), 0.0);
  }
}

// Property: with the model's backlash equal to the servo's, a command arriving from below (after
// the take-up move when coming from above) lands on the requested angle, to the firmware's
// step, from wherever the servo was.
TEST(ServoMap, PulseFromBelowWithTakeUpLandsWhereverTheServoWas) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 500; ++trial) {
    const double backlash_us = sim::uniform(rng, 0.5, 8.0);
    const ServoMap truth(sim::uniform(rng, 1400, 1600), deg_to_rad(sim::uniform(rng, 0.07, 0.11)), 600, 2400,
                          backlash_us);
    sim::SimulatedServo servo(truth, sim::ServoBehaviour{backlash_us, 0.0, 0.0});
    double commanded_us = truth.rest_us();
    for (int move = 0; move < 5; ++move) {
      const double angle = sim::uniform(rng, truth.min_rad() * 0.9, truth.max_rad() * 0.9);
      const double pulse_us = quantise_pulse_us(truth.pulse_from_below_us(angle));
      const ServoApproach approach = servo_approach(truth, pulse_us, commanded_us);
      if (approach.take_up_us) {
        EXPECT_LE(*approach.take_up_us, pulse_us - 2 * backlash_us);
        servo.move_to(*approach.take_up_us, rng);
      }
      EXPECT_EQ(approach.short_us, 0.0);
      const double landed = servo.move_to(approach.pulse_us, rng);
      commanded_us = approach.pulse_us;
      EXPECT_LE(std::abs(landed - angle), truth.gain_rad_per_us() * kPulseStep_us / 2 + 1e-12);
    }
  }
  const ServoMap with(1500, deg_to_rad(0.09), 500, 2500, 4.0);
  EXPECT_FALSE(servo_approach(with, 1600, 1500).take_up_us);         // from below already
  EXPECT_DOUBLE_EQ(*servo_approach(with, 1600, 1700).take_up_us, 1590);  // at least 10 us below
  EXPECT_DOUBLE_EQ(*servo_approach(with, 505, 1700).take_up_us, 500);    // within the limits, a backlash below
  EXPECT_FALSE(servo_approach(ServoMap(), 1600, 1700).take_up_us);      // no backlash: no take-up
  // The board's limits bound the take-up: at 1400..1600 a pulse of 1405.5 takes up at 1400.
  const ServoMap narrow(1500, deg_to_rad(0.09), 1400, 1600, 4.0);
  EXPECT_DOUBLE_EQ(*servo_approach(narrow, 1405.5, 1500).take_up_us, 1400);
  EXPECT_EQ(servo_approach(narrow, 1405.5, 1500).short_us, 0.0);
  // Less than a backlash above the limit the play cannot be taken up: it says by how much.
  EXPECT_DOUBLE_EQ(servo_approach(narrow, 1402.5, 1500).short_us, 1.5);
  const ServoApproach up = servo_approach(narrow, 1405.5, 1403);
  EXPECT_FALSE(up.take_up_us);  // from below already
  EXPECT_THROW(ServoMap(1500, 0.001, 500, 2500, -1.0), InputError);
  EXPECT_THROW(ServoMap(1500, 0.001, 500, 2500, 600.0), InputError);
}

TEST(ServoMap, NominalHobbyServo) {
  const ServoMap servo;  // 1500 us, 0.09 deg/us, 500..2500 us
  EXPECT_NEAR(rad_to_deg(servo.angle_rad(2500)), 90.0, 1e-12);
  EXPECT_NEAR(rad_to_deg(servo.min_rad()), -90.0, 1e-12);
  EXPECT_NEAR(servo.pulse_us(deg_to_rad(9.0)), 1600.0, 1e-9);
  EXPECT_TRUE(servo.pulse_within_limits(2500.0));
  EXPECT_FALSE(servo.pulse_within_limits(2500.5));
}

TEST(ServoMap, QuantisesToHalfMicroseconds) {
  EXPECT_DOUBLE_EQ(quantise_pulse_us(1512.24), 1512.0);
  EXPECT_DOUBLE_EQ(quantise_pulse_us(1512.26), 1512.5);
  EXPECT_DOUBLE_EQ(quantise_pulse_us(1512.5), 1512.5);
  EXPECT_DOUBLE_EQ(quantise_pulse_us(1512.76), 1513.0);
  std::mt19937_64 rng(5);
  const ServoMap servo;
  for (int trial = 0; trial < 1000; ++trial) {
    const double angle = sim::uniform(rng, servo.min_rad(), servo.max_rad());
    const double quantised = servo.quantised_pulse_us(angle);
    EXPECT_DOUBLE_EQ(quantised * 2.0, std::round(quantised * 2.0));
    EXPECT_LE(std::abs(quantised - servo.pulse_us(angle)), kPulseStep_us / 2 + 1e-9);
  }
}

TEST(ServoMap, RejectsBrokenInvariants) {
  EXPECT_THROW(ServoMap(1500, 0.0, 500, 2500), InputError);
  EXPECT_THROW(ServoMap(1500, -0.001, 500, 2500), InputError);
  EXPECT_THROW(ServoMap(1500, 0.001, 2500, 500), InputError);
  EXPECT_THROW(ServoMap(3000, 0.001, 500, 2500), InputError);
  EXPECT_THROW(ServoMap(NAN, 0.001, 500, 2500), InputError);
}

// A bending map over random curves: the curve holds over the calibrated range, beyond it a line
// from its end (value continuous) of its end slope, or of the slopes given (with_beyond_slopes),
// gain stays the slope at rest, and pulse_us inverts angle_rad to 1e-9 us over the limits and
// past them.
TEST(ServoMap, ACurveBendsOverTheCalibratedRangeAndInvertsExactly) {
  std::mt19937_64 rng(17);
  for (int trial = 0; trial < 200; ++trial) {
    const double gain = deg_to_rad(sim::uniform(rng, 0.07, 0.11));
    const double rest = sim::uniform(rng, 1400, 1600);
    const double low = rest - sim::uniform(rng, 100, 900);
    const double high = rest + sim::uniform(rng, 100, 900);
    ServoCurve curve;
    curve.scale_us = std::max(rest - low, high - rest);
    // Up to ~2 deg of bow and ripple at the range's ends: the slope stays positive.
    for (int k = 0; k < 1 + trial % 4; ++k) curve.coefficients_rad.push_back(deg_to_rad(sim::uniform(rng, -0.6, 0.6)));
    const ServoMap map = ServoMap(rest, gain, 500, 2500).with_calibrated_range(low, high).with_curve(curve);
    const auto bend = [&](double pulse) {
      double sum = 0.0;
      for (std::size_t k = 0; k < curve.coefficients_rad.size(); ++k) {
        sum += curve.coefficients_rad[k] * std::pow((pulse - rest) / curve.scale_us, double(k + 2));
      }
      return sum;
    };
    const double chord = gain + (bend(high) - bend(low)) / (high - low);
    EXPECT_NEAR(map.mean_slope_rad_per_us(), chord, 1e-15);
    const double below = sim::uniform(rng, 0.5, 1.5) * gain, above = sim::uniform(rng, 0.5, 1.5) * gain;
    const ServoMap given = map.with_beyond_slopes(below, above);
    EXPECT_EQ(given.with_backlash(2).beyond_slopes_rad_per_us(), std::make_pair(below, above));
    EXPECT_NE(given.with_curve(curve).beyond_slopes_rad_per_us(), std::make_pair(below, above));  // a new curve: its own ends
    for (double pulse = 400; pulse <= 2600; pulse += 7.3) {
      const double inside = std::clamp(pulse, low, high);
      const double end_slope = gain + (bend(inside + 1e-3) - bend(inside - 1e-3)) / 2e-3;
      const double expected = gain * (inside - rest) + bend(inside) + end_slope * (pulse - inside);
      ASSERT_NEAR(map.angle_rad(pulse), expected, 1e-9) << trial << " at " << pulse;
      ASSERT_NEAR(map.slope_rad_per_us(pulse), end_slope, 1e-9);
      ASSERT_NEAR(map.pulse_us(map.angle_rad(pulse)), pulse, 1e-9) << trial << " at " << pulse;
      const double slope_given = pulse < low ? below : pulse > high ? above : end_slope;
      ASSERT_NEAR(given.angle_rad(pulse), gain * (inside - rest) + bend(inside) + slope_given * (pulse - inside), 1e-9);
      ASSERT_NEAR(given.slope_rad_per_us(pulse), slope_given, 1e-9);
      ASSERT_NEAR(given.pulse_us(given.angle_rad(pulse)), pulse, 1e-9) << trial << " at " << pulse;
    }
    EXPECT_NEAR(map.slope_rad_per_us(rest), gain, 1e-15);
    EXPECT_DOUBLE_EQ(map.angle_rad(rest), 0.0);
    EXPECT_NEAR(map.pulse_from_below_us(map.angle_rad(1700)), 1700, 1e-9);
    // The copies keep the curve.
    EXPECT_EQ(map.with_backlash(3).curve().coefficients_rad, curve.coefficients_rad);
    EXPECT_NEAR(map.with_limits(600, 2400).angle_rad(1800), map.angle_rad(1800), 1e-15);
  }
}

TEST(ServoMap, RefusesACurveThatTurnsBackOrHasNoRange) {
  const ServoMap line(1500, deg_to_rad(0.09), 500, 2500);
  ServoCurve fold;
  fold.scale_us = 500;
  fold.coefficients_rad = {0.0, -deg_to_rad(40.0)};  // slope 0.09 - 0.24 deg/us at +-500 us
  EXPECT_THROW(line.with_curve(fold), InputError);  // no calibrated range
  EXPECT_THROW(line.with_calibrated_range(1000, 2000).with_curve(fold), InputError);
  try {
    (void)line.with_calibrated_range(1000, 2000).with_curve(fold);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("must rise"), std::string::npos) << e.what();
  }
  // Narrow enough a range, the same curve rises; widening the range refuses it again.
  const ServoMap narrow = line.with_calibrated_range(1300, 1700).with_curve(fold);
  EXPECT_THROW(narrow.with_calibrated_range(1000, 2000), InputError);
  ServoCurve bad_scale = fold;
  bad_scale.scale_us = 0;
  EXPECT_THROW(line.with_calibrated_range(1300, 1700).with_curve(bad_scale), InputError);
  EXPECT_TRUE(line.with_curve({}).curve().empty());
  // Slopes beyond the range: only a bending map has them, and they rise.
  EXPECT_THROW(line.with_beyond_slopes(0.001, 0.001), InputError);
  EXPECT_THROW(narrow.with_beyond_slopes(0.0, 0.001), InputError);
  EXPECT_THROW(narrow.with_beyond_slopes(0.001, NAN), InputError);
}

}  // namespace
}  // namespace pantilt
