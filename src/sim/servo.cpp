// A hobby servo as it really moves, and the rig of two (scenario.hpp): the true map, with
// backlash, deadband and jitter on each move.
#include "pantilt/sim/random.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::sim {

SimulatedServo::SimulatedServo(const ServoMap& true_map, const ServoBehaviour& behaviour)
    : map_(true_map), behaviour_(behaviour), commanded_us_(true_map.rest_us()) {}

double SimulatedServo::move_to(double pulse_us, Rng& rng) {
  if (pulse_us != commanded_us_) {
    const double direction = pulse_us > commanded_us_ ? 1.0 : -1.0;
    commanded_us_ = pulse_us;
    const double settled_us = pulse_us - direction * behaviour_.backlash_us / 2 +
                              uniform(rng, -behaviour_.deadband_us / 2, behaviour_.deadband_us / 2) +
                              normal(rng, behaviour_.jitter_us);
    angle_rad_ = map_.angle_rad(settled_us);
  }
  return angle_rad_;
}

SimulatedRig::SimulatedRig(const Scenario& scenario, std::uint64_t part)
    : pan_(scenario.truth.pan_servo, scenario.pan_behaviour),
      tilt_(scenario.truth.tilt_servo, scenario.tilt_behaviour),
      rng_(stream(scenario.seed, part)) {}

JointAngles SimulatedRig::move_to(double pan_us, double tilt_us) {
  // The tilt servo rides on the pan arm; both are commanded together, pan first.
  JointAngles angles;
  angles.pan_rad = pan_.move_to(pan_us, rng_);
  angles.tilt_rad = tilt_.move_to(tilt_us, rng_);
  return angles;
}

}  // namespace pantilt::sim
