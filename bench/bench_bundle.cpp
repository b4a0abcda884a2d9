// The bundle fit (calib::Method::bundle) on the synthetic presets' sweeps, at the corner level
// (no images), Monte Carlo over seeds:
//  1. webcam (a ~90 deg lens, k1 -0.27, 8 diagonal poses): the intrinsics it estimates (started
//     from OpenCV's calibrateCamera on the same corners, as pt_calibrate --intrinsics estimate
//     does) against calibrateCamera's own (as the pipeline calls it, and started from the true
//     camera: Zhang's model at its best), as the projection difference over the image (a grid
//     of pixels unprojected with the true camera and projected with the estimated one) and
//     the fx, fy errors; the axes with the camera estimated against the camera known.
//     1b: the same with further board placements (nearer, turned), which tell the focal
//     length from the board's distance. 1c: what the frames can tell at all: the sigmas the
//     fit reports with the camera refined against held, on random webcams, as placements and
//     diagonal poses are added.
//  2. desk (RGB only, PnP): the pan point's mean error along z over seeds, in its sigma, for
//     the bundle fit and for rigid on the PnP corners.
//  3. paper (RGB-D, its detector 3x better than the --pixel-sigma given; two depth noise laws):
//     the bundle fit (pixels and depth) with its noise learned, by the given rgbd model and by
//     the true one, against rigid on the 3D corners; the sigmas each reports.
//  4. Speed: the paper-sized fit, bundle against rigid.
//
//   build/release/bench/bench_bundle [seeds=40] [speed: part 4 alone | information: part 1c alone, on
//   that many webcams (seeds / 5 otherwise)]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/sim/scenario.hpp"
#include "pantilt/vision/dataset_corners.hpp"
#include "bench_support.hpp"

namespace {

using namespace pantilt;

using bench::AxisErrors;
using bench::Rms;

/// The projection difference of an estimated camera (px): a 33 x 19 grid of pixels over the
/// image, each unprojected with the true camera and projected with the estimated one.
struct Projection {
  Rms rms;
  double max = 0.0;
  Rms fx_pct, fy_pct;
  void add(const PinholeCamera& estimate, const PinholeCamera& truth) {
    for (int i = 0; i <= 32; ++i) {
      for (int j = 0; j <= 18; ++j) {
        const Eigen::Vector2d pixel(truth.width * i / 32.0, truth.height * j / 18.0);
        const double miss = (estimate.project(truth.unproject(pixel, 1.0)) - pixel).norm();
        rms.add(miss);
        max = std::max(max, miss);
      }
    }
    fx_pct.add((estimate.fx / truth.fx - 1) * 100);
    fy_pct.add((estimate.fy / truth.fy - 1) * 100);
  }
};

/// The sweep's pixels as the vision module hands them to calibrateCamera.
vision::DatasetCorners detected(const std::vector<sim::FrameObservation>& sweep) {
  vision::DatasetCorners found;
  found.mode = vision::CornerMode::rgb;
  for (const sim::FrameObservation& f : sweep) {
    vision::FrameCorners frame;
    frame.frame = f.frame;
    frame.used = true;
    for (const sim::CornerObservation& c : f.corners) frame.pixels.push_back(c.pixel);
    found.frames.push_back(frame);
  }
  found.frames_used = int(sweep.size());
  return found;
}

calib::Result fit(const calib::Input& input, calib::Method method, calib::Intrinsics intrinsics = calib::Intrinsics::fixed) {
  calib::Options options;
  options.method = method;
  options.intrinsics = intrinsics;
  return calib::calibrate(input, options);
}

double median_ms(const calib::Input& input, calib::Method method, int repeats) {
  return bench::median_ms(repeats, [&] { fit(input, method); });
}

/// 4. Speed: the paper-sized fit, rigid and the bundle fit with its noise held and learned.
void speed() {
  const sim::Scenario paper = sim::paper_scenario(7);
  calib::Input input = pipeline::input_from_sweep(paper, sim::observe_sweep(paper));
  const double rigid_ms = median_ms(input, calib::Method::rigid, 7);
  const double learned_ms = median_ms(input, calib::Method::bundle, 7);
  input.noise.kind = calib::NoiseModel::Kind::rgbd;
  const double fixed_ms = median_ms(input, calib::Method::bundle, 7);
  std::printf("\n4. paper-sized fit (39 frames x 70 corners), median of 7:\n\n| fit | ms | ratio |\n|---|---|---|\n");
  std::printf("| rigid, learned (baseline) | %.1f | 1.00 |\n| bundle, rgbd model (rigid, then one pixel and depth fit) | %.1f | "
              "%.2f |\n| bundle, learned (rigid learned, then pixel and depth fits until the noise settles) | %.1f | %.2f |\n",
              rigid_ms, fixed_ms, fixed_ms / rigid_ms, learned_ms, learned_ms / rigid_ms);
}

/// 1c. What the frames can tell at all: on `webcams` random webcams with strong lenses (the
/// random-webcam preset, seeds 1-), noise-free sweeps, the sigmas the bundle fit reports from
/// its noise model alone with the camera refined against held, as placements and diagonal
/// poses are added. The axes' directions with the camera estimated can come no closer to the
/// known camera's than this ratio, whatever the estimator.
void information(int webcams) {
  std::printf("\n1c. random-webcam preset, %d seeds (1-), noise-free: the fit's own sigmas, camera refined / camera "
              "known\n\n| sweep | frames | seeds (the board in view) | direction sigma ratio (RMS) | point sigma ratio (RMS) "
              "|\n|---|---|---|---|---|\n",
              webcams);
  const std::vector<BoardPlacement> five{{0.5, 0.0}, {1.0, 45.0}, {1.0, -45.0}, {0.7, 30.0}, {0.7, -30.0}};
  std::vector<BoardPlacement> seven = five;
  seven.insert(seven.end(), {{1.4, 30.0}, {1.4, -30.0}});
  struct Frames {
    const char* name;
    std::vector<BoardPlacement> placements;
    int mixed;  // diagonal poses; -1: the preset's
  };
  for (const Frames& frames : {Frames{"one placement (baseline)", {}, -1}, Frames{"standard_placements", standard_placements(), -1},
                               Frames{"standard_placements, 16 diagonal poses", standard_placements(), 16},
                               Frames{"standard_placements, 32 diagonal poses", standard_placements(), 32},
                               Frames{"five placements (and 0.7:30, 0.7:-30)", five, -1},
                               Frames{"seven placements (and 1.4:30, 1.4:-30)", seven, -1}}) {
    Rms direction, point;
    std::size_t count = 0;
    int used = 0;
    for (int seed = 1; seed <= webcams; ++seed) {
      sim::Scenario s = sim::random_webcam_scenario(std::uint64_t(seed));
      s.placements = frames.placements;
      // The nearer placement where a live session asks for it (half the distance, or as near
      // as the board stays wholly in view).
      if (!s.placements.empty()) s.placements.front().distance_factor = sim::nearer_placement_factor(s);
      if (frames.mixed >= 0) s.mixed_frames = frames.mixed;
      std::vector<sim::FrameObservation> sweep;
      try {
        sweep = sim::observe_sweep(s);
      } catch (const InputError&) {
        continue;  // a placement the board cannot take wholly in view: this seed sits it out
      }
      count = sweep.size();
      ++used;
      const calib::Input input = pipeline::input_from_sweep(s, sweep, pipeline::SweepCorners::truth);
      calib::Options options;
      options.method = calib::Method::bundle;
      options.scale_by_residuals = false;  // noise-free corners: the sigmas from the noise model alone
      options.learn_noise = false;
      options.intrinsics = calib::Intrinsics::refine;
      const calib::Result refined = calib::calibrate(input, options);
      options.intrinsics = calib::Intrinsics::fixed;
      const calib::Result held = calib::calibrate(input, options);
      direction.add(calib::direction_sigma_deg(refined) / calib::direction_sigma_deg(held));
      point.add(calib::point_sigma_mm(refined) / calib::point_sigma_mm(held));
    }
    std::printf("| %s | %zu | %d of %d | %.2f | %.2f |\n", frames.name, count, used, webcams, direction.value(),
                point.value());
  }
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::max(2, std::atoi(argv[1])) : 40;
  if (argc > 2 && std::string(argv[2]) == "speed") {
    speed();
    return 0;
  }
  if (argc > 2 && std::string(argv[2]) == "information") {
    information(seeds);
    return 0;
  }

  // 1. The webcam: intrinsics and axes.
  Projection opencv, opencv_from_truth, bundle;
  AxisErrors known, estimated, rigid_known;
  for (int seed = 0; seed < seeds; ++seed) {
    const sim::Scenario s = sim::webcam_scenario(std::uint64_t(6000 + seed));
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    const vision::IntrinsicsEstimate zhang =
        vision::estimate_intrinsics(detected(sweep), s.board, s.truth.camera.width, s.truth.camera.height);
    opencv.add(zhang.camera, s.truth.camera);
    opencv_from_truth.add(vision::estimate_intrinsics(detected(sweep), s.board, s.truth.camera.width, s.truth.camera.height,
                                                      &s.truth.camera)
                              .camera,
                          s.truth.camera);
    // As the pipeline does: the PnP corners (the rigid start) from the estimated camera.
    sim::Scenario believed = s;
    believed.truth.camera = zhang.camera;
    const calib::Result from_zhang =
        fit(pipeline::input_from_sweep(believed, sweep), calib::Method::bundle, calib::Intrinsics::refine);
    bundle.add(from_zhang.model.camera, s.truth.camera);
    estimated.add(from_zhang.model, s.truth);
    const calib::Input input = pipeline::input_from_sweep(s, sweep);
    known.add(fit(input, calib::Method::bundle).model, s.truth);
    rigid_known.add(fit(input, calib::Method::rigid).model, s.truth);
  }
  std::printf("1. webcam preset, %d seeds (6000-), %zu frames of 9 x 6 corners, 0.05 px:\n\n", seeds,
              sim::sweep_pulses(sim::webcam_scenario(6000)).size());
  std::printf("| intrinsics | projection RMS (px) | projection max (px) | fx RMS (%%) | fy RMS (%%) | baseline RMS / RMS |\n");
  std::printf("|---|---|---|---|---|---|\n");
  std::printf("| calibrateCamera (baseline) | %.3f | %.3f | %.3f | %.3f | 1.00 |\n", opencv.rms.value(), opencv.max,
              opencv.fx_pct.value(), opencv.fy_pct.value());
  std::printf("| calibrateCamera started from the true camera | %.3f | %.3f | %.3f | %.3f | %.2f |\n",
              opencv_from_truth.rms.value(), opencv_from_truth.max, opencv_from_truth.fx_pct.value(),
              opencv_from_truth.fy_pct.value(), opencv.rms.value() / opencv_from_truth.rms.value());
  std::printf("| bundle, estimated | %.3f | %.3f | %.3f | %.3f | %.2f |\n\n", bundle.rms.value(), bundle.max,
              bundle.fx_pct.value(), bundle.fy_pct.value(), opencv.rms.value() / bundle.rms.value());
  std::printf("| axes | direction RMS (deg) | point across z RMS (mm) | point along z RMS (mm) | point / camera known |\n");
  std::printf("|---|---|---|---|---|\n");
  for (const auto& [name, e] : {std::pair{"bundle, camera known (baseline)", &known},
                                std::pair{"bundle, camera estimated", &estimated}, std::pair{"rigid (PnP), camera known", &rigid_known}}) {
    std::printf("| %s | %.5f | %.3f | %.3f | %.2f |\n", name, e->direction.value(), e->lateral.value(), e->along_z.value(),
                e->point() / known.point());
  }

  // 1b. Board placements at another distance and angle (Scenario::placements): how much of
  // the camera-estimated loss they win back. The camera refined from the truth, to count only
  // what the frames tell; the reported sigma against the spread.
  std::printf("\n1b. webcam preset, %d seeds (6000-): further board placements (pt_sim --placements)\n\n", seeds);
  std::printf("| placements | frames | point RMS, camera refined (mm) | reported (mm) | point RMS, camera known (mm) | "
              "refined / known | gain RMS refined / known (%%) |\n|---|---|---|---|---|---|---|\n");
  for (const auto& [name, placements] :
       {std::pair{"none (baseline)", std::vector<BoardPlacement>{}},
        std::pair{"0.5:0 (nearer)", std::vector<BoardPlacement>{{0.5, 0.0}}},
        std::pair{"1:45 (turned)", std::vector<BoardPlacement>{{1.0, 45.0}}},
        std::pair{"0.5:0,1:45", std::vector<BoardPlacement>{{0.5, 0.0}, {1.0, 45.0}}},
        std::pair{"0.5:0,1:45,1:-45 (standard_placements)", standard_placements()}}) {
    AxisErrors refined, held;
    Rms gain_refined, gain_held;  // both servos' gains at rest, % of the truth's
    const auto add_gains = [](Rms& rms, const PanTiltModel& m, const PanTiltModel& t) {
      rms.add(100 * (m.pan_servo.gain_rad_per_us() / t.pan_servo.gain_rad_per_us() - 1));
      rms.add(100 * (m.tilt_servo.gain_rad_per_us() / t.tilt_servo.gain_rad_per_us() - 1));
    };
    double reported_sum = 0.0;
    std::size_t frames = 0;
    for (int seed = 0; seed < seeds; ++seed) {
      sim::Scenario s = sim::webcam_scenario(std::uint64_t(6000 + seed));
      s.placements = placements;
      const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
      frames = sweep.size();
      const calib::Input input = pipeline::input_from_sweep(s, sweep);
      const calib::Result r = fit(input, calib::Method::bundle, calib::Intrinsics::refine);
      refined.add(r.model, s.truth);
      add_gains(gain_refined, r.model, s.truth);
      reported_sum += r.pan.point_mm * r.pan.point_mm + r.tilt.point_mm * r.tilt.point_mm;
      const calib::Result camera_known = fit(input, calib::Method::bundle);
      held.add(camera_known.model, s.truth);
      add_gains(gain_held, camera_known.model, s.truth);
    }
    std::printf("| %s | %zu | %.3f | %.3f | %.3f | %.2f | %.3f / %.3f |\n", name, frames, refined.point(),
                std::sqrt(reported_sum / (2.0 * seeds)), held.point(), refined.point() / held.point(), gain_refined.value(),
                gain_held.value());
  }

  information(std::max(2, seeds / 5));

  // 2. The desk: the pan point's mean error along z, in its sigma.
  struct Bias {
    double error_mm = 0.0;
    double sigma_mm = 0.0;
  } bundle_bias, rigid_bias;
  for (int seed = 0; seed < seeds; ++seed) {
    const sim::Scenario s = sim::desk_scenario(std::uint64_t(7000 + seed));
    const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
    for (const auto& [method, bias] : {std::pair{calib::Method::bundle, &bundle_bias}, std::pair{calib::Method::rigid, &rigid_bias}}) {
      const calib::Result r = fit(input, method);
      bias->error_mm += (r.model.pan_axis.point().z() - s.truth.pan_axis.point().z()) * 1e3 / seeds;
      bias->sigma_mm += r.pan.point_mm / seeds;
    }
  }
  std::printf("\n2. desk preset, %d seeds (7000-): the pan point's mean z error\n\n| fit | mean z error (mm) | mean sigma (mm) | "
              "in sigmas |\n|---|---|---|---|\n", seeds);
  for (const auto& [name, b] : {std::pair{"rigid (PnP corners)", &rigid_bias}, std::pair{"bundle", &bundle_bias}}) {
    std::printf("| %s | %+.4f | %.4f | %+.2f |\n", name, b->error_mm, b->sigma_mm, b->error_mm / b->sigma_mm);
  }

  // 3. The paper rig, RGB-D, its detector 3 times better (0.03 px) than the --pixel-sigma it
  // is given (0.1 px), its depths by Kinect v2's curve and by 0.6 z^2 mm: rigid and the bundle
  // fit with their noise learned; the bundle fit weighed by the given model held (the fixed
  // rgbd model: what it did before it learned its own) and by the sensor's true noise; the
  // reported sigmas against the spread.
  struct PaperFit {
    const char* name;
    calib::Method method;
    int noise;  // 0: learned, 1: rgbd as given, 2: the sensor's true model
    AxisErrors errors;
    Rms gain, sigma_direction, sigma_point;
  };
  const int paper_seeds = std::max(2, seeds / 2);
  for (const sim::DepthNoise law : {sim::DepthNoise::kinect_v2, sim::DepthNoise::quadratic}) {
    PaperFit paper_fits[] = {{"rigid, learned (baseline)", calib::Method::rigid, 0, {}, {}, {}, {}},
                             {"bundle, rgbd model as given", calib::Method::bundle, 1, {}, {}, {}, {}},
                             {"bundle, learned", calib::Method::bundle, 0, {}, {}, {}, {}},
                             {"bundle, the true model", calib::Method::bundle, 2, {}, {}, {}, {}}};
    Rms learned_pixel, learned_depth;
    for (int seed = 0; seed < paper_seeds; ++seed) {
      sim::Scenario s = sim::paper_scenario(std::uint64_t(8000 + seed));
      s.sensor.depth_noise_law = law;
      s.sensor.pixel_sigma_px = 0.03;
      calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
      input.noise.pixel_sigma_px = 0.1;
      input.noise.learned.lateral_px = 0.1;
      for (PaperFit& f : paper_fits) {
        calib::Input weighed = input;
        calib::Options options;
        options.method = f.method;
        if (f.noise == 1) weighed.noise.kind = calib::NoiseModel::Kind::rgbd;
        if (f.noise == 2) weighed.noise = pipeline::sensor_noise_model(s);
        options.learn_noise = f.noise == 0;
        const calib::Result r = calib::calibrate(weighed, options);
        f.errors.add(r.model, s.truth);
        f.gain.add((r.model.pan_servo.gain_rad_per_us() / s.truth.pan_servo.gain_rad_per_us() - 1) * 100);
        f.gain.add((r.model.tilt_servo.gain_rad_per_us() / s.truth.tilt_servo.gain_rad_per_us() - 1) * 100);
        for (const calib::JointUncertainty* u : {&r.pan, &r.tilt}) {
          f.sigma_direction.add(u->direction_deg);
          f.sigma_point.add(u->point_mm);
        }
        if (f.method == calib::Method::bundle && f.noise == 0 && r.learned_noise) {
          const double z = s.truth.camera_from_world(s.world_T_board.translation(), 0.0, 0.0).z();
          calib::NoiseModel learned;
          learned.kind = calib::NoiseModel::Kind::learned;
          learned.learned = r.learned_noise->components;
          learned_pixel.add(r.learned_noise->components.lateral_px / 0.03 - 1);
          learned_depth.add(learned.depth_sigma_m(z) / sim::depth_sigma_m(law, z) - 1);
        }
      }
    }
    std::printf("\n3. paper preset (RGB-D), depth noise %s, 0.03 px given as 0.1, %d seeds (8000-):\n\n| fit | direction "
                "RMS (deg) | its sigma | point RMS (mm) | its sigma | gain RMS (%%) | point / rigid |\n"
                "|---|---|---|---|---|---|---|\n",
                sim::to_string(law), paper_seeds);
    for (const PaperFit& f : paper_fits) {
      std::printf("| %s | %.5f | %.5f | %.3f | %.3f | %.3f | %.2f |\n", f.name, f.errors.direction.value(),
                  f.sigma_direction.value(), f.errors.point(), f.sigma_point.value(), f.gain.value(),
                  f.errors.point() / paper_fits[0].errors.point());
    }
    std::printf("\nThe bundle's learned pixel sigma off the truth by %.1f %% RMS, its depth sigma at the board by %.1f %%.\n",
                learned_pixel.value() * 100, learned_depth.value() * 100);
  }

  speed();
  return 0;
}
