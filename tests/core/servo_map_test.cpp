// ServoMap: pulse <-> angle round trips, limits, quantisation to the firmware's 0.5 us step.
#include "pantilt/core/servo_map.hpp"

#include <gtest/gtest.h>

#include <random>

#include "pantilt/sim/presets.hpp"

namespace pantilt {
namespace {

TEST(ServoMap, PulseAngleRoundTrip) {
  std::mt19937_64 rng(4);
  for (int trial = 0; trial < 1000; ++trial) {
    const ServoMapd servo(sim::uniform(rng, 1000, 2000), deg_to_rad(sim::uniform(rng, 0.05, 0.2)),
                          sim::uniform(rng, 400, 1000), sim::uniform(rng, 2000, 2600));
    const double pulse = sim::uniform(rng, servo.min_us(), servo.max_us());
    EXPECT_NEAR(servo.pulse_us(servo.angle_rad(pulse)), pulse, 1e-9);
    EXPECT_DOUBLE_EQ(servo.angle_rad(servo.rest_us()), 0.0);
    EXPECT_LT(servo.min_rad(), 0.0);
    EXPECT_GT(servo.max_rad(), 0.0);
  }
}

TEST(ServoMap, NominalHobbyServo) {
  const ServoMapd servo;  // 1500 us, 0.09 deg/us, 500..2500 us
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
  const ServoMapd servo;
  for (int trial = 0; trial < 1000; ++trial) {
    const double angle = sim::uniform(rng, servo.min_rad(), servo.max_rad());
    const double quantised = servo.quantised_pulse_us(angle);
    EXPECT_DOUBLE_EQ(quantised * 2.0, std::round(quantised * 2.0));
    EXPECT_LE(std::abs(quantised - servo.pulse_us(angle)), kPulseStep_us / 2 + 1e-9);
  }
}

TEST(ServoMap, RejectsBrokenInvariants) {
  EXPECT_THROW(ServoMapd(1500, 0.0, 500, 2500), InputError);
  EXPECT_THROW(ServoMapd(1500, -0.001, 500, 2500), InputError);
  EXPECT_THROW(ServoMapd(1500, 0.001, 2500, 500), InputError);
  EXPECT_THROW(ServoMapd(3000, 0.001, 500, 2500), InputError);
  EXPECT_THROW(ServoMapd(NAN, 0.001, 500, 2500), InputError);
}

}  // namespace
}  // namespace pantilt
