// The servo maps' form, rule against rule (issue 28: no curve by chance), measured in the same
// run: how each rule for choosing a map's curve terms does
//  1. on servos that do not bend (sim::with_straight_servos of the random and paper presets,
//     their settling error and jitter kept): how often a curve is chosen (pan or tilt), and the
//     map's RMS error over the pulses the sweep saw against the true (straight) map, next to the
//     line's (curves off) on the same data;
//  2. on servos that bend (the paper preset), over the servos' whole working range with five
//     board stations about pan and two about tilt: the targeting RMSE (mm) against the oracle's;
//     and from one board (the same targets, the maps extended beyond their sweep).
// Rigid fits of the sweep's measured 3D corners (the in-memory sweep, no images).
//
//   build/release/bench/bench_servo_maps [seeds=50] [working-range seeds=5]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bench_support.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/eval/targeting.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/scenario.hpp"

namespace {

using namespace pantilt;

struct Rule {
  const char* name;
  calib::CurveCriterion criterion;
  double penalty;
};

const std::vector<Rule>& rules() {
  static const std::vector<Rule> all = {{"AICc", calib::CurveCriterion::aicc, 0.0},
                                        {"BIC", calib::CurveCriterion::bic, 0.0},
                                        {"penalty 6.6 (1 %)", calib::CurveCriterion::penalty, 6.63},
                                        {"penalty 10.8 (0.1 %)", calib::CurveCriterion::penalty, 10.83},
                                        {"gated 3.8 (5 %): AICc's terms, a curve only 3.8 better than the line", calib::CurveCriterion::gated, 3.84},
                                        {"gated 6.6 (1 %)", calib::CurveCriterion::gated, 6.63},
                                        {"gated 10.8 (0.1 %)", calib::CurveCriterion::gated, 10.83}};
  return all;
}

calib::Options options_of(const Rule& rule) {
  calib::Options options;
  options.curve_criterion = rule.criterion;
  options.curve_penalty = rule.penalty;
  return options;
}

/// The RMS difference (deg) between an estimated map and the true one over the pulses the
/// sweep saw, both servos.
double map_error_deg(const calib::Result& r, const sim::Scenario& s) {
  bench::Rms rms;
  for (const auto& [estimate, truth] : {std::pair{&r.model.pan_servo, &s.truth.pan_servo}, std::pair{&r.model.tilt_servo, &s.truth.tilt_servo}}) {
    const double low = estimate->calibrated_low_us();
    const double high = estimate->calibrated_high_us();
    for (int i = 0; i <= 100; ++i) {
      const double pulse = low + (high - low) * i / 100.0;
      rms.add(rad_to_deg(estimate->angle_rad(pulse) - truth->angle_rad(pulse)));
    }
  }
  return rms.value();
}

double mean_rmse_mm(const eval::Experiment& e, eval::Method method) {
  for (const eval::MethodSummary& s : e.summary) {
    if (s.method == method) return s.mean.rmse_mm;
  }
  return NAN;
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(1, std::atoi(argv[1])) : 50;
  const int range_seeds = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;

  std::printf("1. Servos that do not bend: %d seeds each of random and paper (rigid fits)\n\n", seeds);
  std::printf("| rule | curve chosen | map error, deg RMS | line's, deg RMS | ratio |\n|---|---|---|---|---|\n");
  std::vector<sim::Scenario> straight;
  std::vector<calib::Input> inputs;
  for (int seed = 1; seed <= seeds; ++seed) {
    for (const char* preset : {"random", "paper"}) {
      straight.push_back(sim::with_straight_servos(sim::scenario_by_name(preset, std::uint64_t(seed))));
      inputs.push_back(pipeline::input_from_sweep(straight.back(), sim::observe_sweep(straight.back())));
    }
  }
  std::vector<double> line_error;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    calib::Options line;
    line.servo_curves = false;
    line_error.push_back(map_error_deg(calib::calibrate(inputs[i], line), straight[i]));
  }
  for (const Rule& rule : rules()) {
    int curves = 0;
    double error = 0.0;
    double line = 0.0;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      const calib::Result r = calib::calibrate(inputs[i], options_of(rule));
      curves += !r.model.pan_servo.curve().empty() || !r.model.tilt_servo.curve().empty();
      error += map_error_deg(r, straight[i]) / double(inputs.size());
      line += line_error[i] / double(inputs.size());
    }
    std::printf("| %s | %d of %zu (%.1f %%) | %.4f | %.4f | %.2fx |\n", rule.name, curves, inputs.size(),
                100.0 * curves / double(inputs.size()), error, line, error / line);
    std::fflush(stdout);
  }

  std::printf("\n2. Servos that bend (paper), targets over the working range, %d seeds: RMSE mm\n\n", range_seeds);
  std::printf("| rule | 7 stations | oracle | ratio | 1 station | oracle | ratio |\n|---|---|---|---|---|---|---|\n");
  for (const Rule& rule : rules()) {
    eval::ExperimentOptions options;
    options.seeds.clear();
    for (int seed = 1; seed <= range_seeds; ++seed) options.seeds.push_back(std::uint64_t(seed));
    options.methods = {eval::Method::pantilt, eval::Method::oracle};
    options.targets = eval::TargetSet::full;
    options.stations = 5;
    options.tilt_stations = 2;
    options.fit = options_of(rule);
    const eval::Experiment covered = eval::run_experiment("paper", options);
    options.stations = 1;
    options.tilt_stations = 0;
    const eval::Experiment one = eval::run_experiment("paper", options);
    const double c = mean_rmse_mm(covered, eval::Method::pantilt);
    const double co = mean_rmse_mm(covered, eval::Method::oracle);
    const double o = mean_rmse_mm(one, eval::Method::pantilt);
    const double oo = mean_rmse_mm(one, eval::Method::oracle);
    std::printf("| %s | %.2f | %.2f | %.2fx | %.2f | %.2f | %.2fx |\n", rule.name, c, co, c / co, o, oo, o / oo);
    std::fflush(stdout);
  }
  return 0;
}
