// Calibration accuracy and speed on the synthetic `paper` preset.
//  1. Accuracy: Monte-Carlo RMSE over seeds of each method's direction (deg), point (mm) and
//     gain (%) errors against the truth, next to the Cramer-Rao bound: the rigid model's
//     1-sigma from its Fisher information at the truth (noise-free sweep, unscaled covariance).
//  2. Speed: the paper-sized problem (39 frames x 70 corners) from 3D corners to the result,
//     and how the solve time grows with the number of frames.
//  3. Noise models: on corners whose depth noise follows each of four laws, the learned model
//     (the default) against the sensor's true model and the fixed rgbd and isotropic ones, and
//     the learned model's time against rgbd's.
//
//   build/release/bench/bench_calibrate [seeds=50]
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/scenario.hpp"
#include "bench_support.hpp"

namespace {

using namespace pantilt;

calib::Input input_from(const sim::Scenario& s, bool noisy) {
  return pipeline::input_from_sweep(s, sim::observe_sweep(s), noisy ? pipeline::SweepCorners::measured : pipeline::SweepCorners::truth);
}

struct Errors {
  double direction = 0, point = 0, gain = 0;
  std::array<double, 2> axis_point{};  ///< pan's, tilt's
  int n = 0;
  void add(const calib::Result& r, const sim::Scenario& s) {
    for (const auto& [a, t, g, tg] : {std::tuple{&r.model.pan_axis, &s.truth.pan_axis, r.model.pan_servo.gain_rad_per_us(), s.truth.pan_servo.gain_rad_per_us()},
                                      std::tuple{&r.model.tilt_axis, &s.truth.tilt_axis, r.model.tilt_servo.gain_rad_per_us(), s.truth.tilt_servo.gain_rad_per_us()}}) {
      direction += std::pow(rad_to_deg(direction_difference_rad(*a, *t)), 2);
      point += std::pow((a->point() - t->point()).norm() * 1e3, 2);
      axis_point[a == &r.model.pan_axis ? 0 : 1] += std::pow((a->point() - t->point()).norm() * 1e3, 2);
      gain += std::pow((g / tg - 1) * 100, 2);
      ++n;
    }
  }
  double rms(double sum) const { return std::sqrt(sum / n); }
};

double milliseconds(const calib::Input& input, int repeats, const calib::Options& options = {}) {
  return bench::median_ms(repeats, [&] { calib::calibrate(input, options); });
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(2, std::atoi(argv[1])) : 50;
  // 1. Accuracy.
  Errors linear, joint, rigid, refined;
  for (int seed = 0; seed < seeds; ++seed) {
    const sim::Scenario s = sim::paper_scenario(std::uint64_t(5000 + seed));
    const calib::Input input = input_from(s, true);
    for (const auto& [method, errors] : {std::pair{calib::Method::linear, &linear}, std::pair{calib::Method::joint, &joint},
                                         std::pair{calib::Method::rigid, &rigid}, std::pair{calib::Method::refined, &refined}}) {
      calib::Options options;
      options.method = method;
      errors->add(calib::calibrate(input, options), s);
    }
  }
  // The bound: the rigid model's covariance at the truth from the noise model alone.
  calib::Options at_truth;
  at_truth.scale_by_residuals = false;
  at_truth.robust_scale_sigma = 0.0;
  // (Weighed by the sensor's true model: a noise-free sweep has no noise to learn.)
  calib::Input truth = input_from(sim::paper_scenario(5000), false);
  truth.noise = pipeline::sensor_noise_model(sim::paper_scenario(5000));
  const calib::Result bound = calib::calibrate(truth, at_truth);
  const double bound_direction = std::sqrt((std::pow(bound.pan.direction_deg, 2) + std::pow(bound.tilt.direction_deg, 2)) / 2);
  const double bound_point = std::sqrt((std::pow(bound.pan.point_mm, 2) + std::pow(bound.tilt.point_mm, 2)) / 2);
  std::printf("Accuracy over %d seeds of the paper preset (RMSE over both axes):\n\n", seeds);
  std::printf("| method | direction (deg) | point (mm) | gain (%%) | direction / bound | point / bound |\n|---|---|---|---|---|---|\n");
  for (const auto& [name, e] : {std::pair{"linear", &linear}, std::pair{"joint", &joint}, std::pair{"rigid", &rigid},
                                std::pair{"refined", &refined}}) {
    std::printf("| %s | %.4f | %.3f | %.3f | %.2f | %.2f |\n", name, e->rms(e->direction), e->rms(e->point), e->rms(e->gain),
                e->rms(e->direction) / bound_direction, e->rms(e->point) / bound_point);
  }
  std::printf("| Cramer-Rao bound (rigid model) | %.4f | %.3f | | 1.00 | 1.00 |\n\n", bound_direction, bound_point);

  // 2. Speed.
  std::printf("Speed (rigid, rgbd noise held, median):\n\n| frames | corners | ms | ms per frame |\n|---|---|---|---|\n");
  const std::vector<int> sizes{39, 100, 300, 1000};
  std::vector<double> times;
  for (const int frames : sizes) {
    sim::Scenario s = sim::paper_scenario(7);
    s.pan_frames = int(std::lround((frames - 1) * 28.0 / 38.0));
    s.tilt_frames = frames - 1 - s.pan_frames;
    calib::Input input = input_from(s, true);
    input.noise.kind = calib::NoiseModel::Kind::rgbd;  // one fit; the learned model's cost: part 3
    times.push_back(milliseconds(input, frames <= 100 ? 7 : 3));
    std::printf("| %d | %d | %.1f | %.2f |\n", frames, frames * 70, times.back(), times.back() / frames);
  }
  // Growth: time ~ frames^k between the smallest and the largest size (k = 1: linear).
  std::printf("\nGrowth exponent from %d to %d frames: %.2f\n\n", sizes.front(), sizes.back(),
              std::log(times.back() / times.front()) / std::log(double(sizes.back()) / sizes.front()));

  // 3. Noise models on four depth noise laws (3D corners, no image paths): the rigid fit's
  // RMS axis-point errors over both axes weighed by the learned model (--noise auto), the
  // sensor's true model, rgbd and isotropic (what auto chose for corners without depth image
  // paths before it learned); the learned model's time against rgbd's.
  std::printf("Noise models, rigid, %d seeds of the paper preset (RMS point error over both axes, mm):\n\n", seeds);
  std::printf("| depth noise | learned (auto) | true model | rgbd | isotropic | learned / true | spread / learned sigma |\n"
              "|---|---|---|---|---|---|---|\n");
  std::array<Errors, 4> kinect;
  for (const sim::DepthNoise law :
       {sim::DepthNoise::kinect_v2, sim::DepthNoise::constant, sim::DepthNoise::quadratic, sim::DepthNoise::isotropic}) {
    std::array<Errors, 4> errors;
    double reported = 0.0;
    for (int seed = 0; seed < seeds; ++seed) {
      sim::Scenario s = sim::paper_scenario(std::uint64_t(6000 + seed));
      s.sensor.depth_noise_law = law;
      calib::Input input = input_from(s, true);
      const calib::Result learned = calib::calibrate(input);
      errors[0].add(learned, s);
      reported += (learned.pan.point_mm + learned.tilt.point_mm) / 2;
      calib::Options held;
      held.learn_noise = false;
      input.noise = pipeline::sensor_noise_model(s);
      errors[1].add(calib::calibrate(input, held), s);
      input.noise.kind = calib::NoiseModel::Kind::rgbd;
      errors[2].add(calib::calibrate(input), s);
      input.noise.kind = calib::NoiseModel::Kind::isotropic;
      input.noise.sigma_m = 1e-3;
      errors[3].add(calib::calibrate(input), s);
    }
    std::printf("| %s |", sim::to_string(law));
    for (const Errors& e : errors) std::printf(" %.3f |", e.rms(e.point));
    std::printf(" %.3f | %.2f |\n", errors[0].rms(errors[0].point) / errors[1].rms(errors[1].point),
                errors[0].rms(errors[0].point) / (reported / seeds));
    if (law == sim::DepthNoise::kinect_v2) kinect = errors;
  }
  // The table: each axis' point error on Kinect-like corners, by model.
  std::printf("\nKinect v2's curve, each axis (RMS point error, mm):\n\n| noise model | pan offset | tilt offset |\n|---|---|---|\n");
  for (const auto& [name, k] : {std::pair{"isotropic (auto before issue 18)", 3}, std::pair{"rgbd", 2}, std::pair{"learned (auto)", 0}}) {
    const Errors& e = kinect[std::size_t(k)];
    std::printf("| %s | %.3f | %.3f |\n", name, std::sqrt(e.axis_point[0] / (e.n / 2)), std::sqrt(e.axis_point[1] / (e.n / 2)));
  }
  calib::Input timed = input_from(sim::paper_scenario(7), true);
  const double learned_ms = milliseconds(timed, 7);
  timed.noise.kind = calib::NoiseModel::Kind::rgbd;
  const double rgbd_ms = milliseconds(timed, 7);
  std::printf("\nTime, rigid on the paper sweep (39 frames), median of 7: learned %.1f ms, rgbd %.1f ms (%.2fx)\n",
              learned_ms, rgbd_ms, learned_ms / rgbd_ms);
  return 0;
}
