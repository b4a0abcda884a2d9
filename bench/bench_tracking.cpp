// Tracking: pantilt's tracker (capture/tracking.hpp: the world-frame filter, the pose at each
// exposure, the lead) against the hobby baseline (a PID per axis on the pixel error), on the
// same synthetic rigs, targets and clock (capture/sim_tracking.hpp: servos slewing at 4400 us/s
// with the preset's backlash, deadband and jitter, 20 ms command latency; a 30 fps camera, 50 ms
// from exposure to arrival, a 10 cm red disc at 2 m, 0.2 px detector noise; images at half size).
// Both controllers get pantilt's calibration from each seed's sweep (the PID only for which way
// each servo turns the image, as a user finds by hand). The PID's gains are tuned fairly: a grid
// search per preset over kp, ki, kd (us per px, per px s, s per px) for the least mean RMS
// pointing error over the step, the two constant velocities and the sinusoid on seed 1.
//
// Printed per preset, means over the seeds: the 20 deg step's overshoot (deg) and settling
// (within 2 %, s); RMS pixel error at 10 and 30 deg/s, on a 10 deg sinusoid (4 s) and a random
// wander; the mean u error at 30 deg/s (a steady lag); commands per second at rest; RMS error at
// 20 deg/s as 40, 100 and 200 ms of camera latency are added (known to the tracker).
//
//   build/release/bench/bench_tracking [seeds=3]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/eval/targeting.hpp"
#include "pantilt/pipeline/calibration_input.hpp"

namespace {

using namespace pantilt;
using capture::SimTrackingRun;
using capture::TargetMotion;

struct Trial {
  std::string spec;
  double latency_s = 0.05;
};

/// One run: the tracker (gains empty) or the PID.
SimTrackingRun run(const sim::Scenario& s, const PanTiltModel& model, const Trial& trial, double duration_s,
                   const std::optional<capture::PidGains>& pid_pan = {}, const std::optional<capture::PidGains>& pid_tilt = {}) {
  capture::SimTrackingOptions options;
  options.duration_s = duration_s;
  options.camera.latency_s = trial.latency_s;
  const double rest_pan = model.pan_servo.rest_us(), rest_tilt = model.tilt_servo.rest_us();
  const TargetMotion motion = capture::target_motion(trial.spec);
  if (pid_pan) {
    capture::PixelPid pid(model, *pid_pan, *pid_tilt, std::nullopt, rest_pan, rest_tilt);
    return capture::run_sim_tracking(s, motion, pid, model.camera, options);
  }
  capture::TrackerOptions t;
  t.slew_us_per_s = options.slew_us_per_s;
  t.command_latency_s = options.command_latency_s;
  t.camera_latency_s = trial.latency_s;
  t.detection_sigma_px = options.camera.detection_sigma_px;
  capture::Tracker tracker(model, t, rest_pan, rest_tilt, 0.0);
  return capture::run_sim_tracking(s, motion, tracker, model.camera, options);
}

/// The span of a trial that is scored: after the motion starts and the loop has caught up.
std::pair<double, double> scored(const TargetMotion& m, double duration_s) {
  switch (m.kind) {
    case TargetMotion::Kind::constant:
    case TargetMotion::Kind::stops: return {m.at_s + 0.5, m.stop_s};
    default: return {1.0, duration_s};
  }
}

double duration_of(const TargetMotion& m) {
  return m.kind == TargetMotion::Kind::constant ? m.stop_s : m.kind == TargetMotion::Kind::step ? 2.5 : 6.0;
}

struct Figures {
  double overshoot_deg = 0, settling_s = 0, rms10 = 0, rms30 = 0, sinusoid = 0, random = 0, lag30 = 0, rest = 0;
  double latency[3] = {0, 0, 0};
};
// (a mean over seeds is NaN when one seed's step never settles: printed as "never")

Figures figures(const sim::Scenario& s, const PanTiltModel& model, const std::optional<capture::PidGains>& pan = {},
                const std::optional<capture::PidGains>& tilt = {}) {
  Figures f;
  const auto rms_of = [&](const Trial& trial) {
    const TargetMotion m = capture::target_motion(trial.spec);
    const double d = duration_of(m);
    const SimTrackingRun r = run(s, model, trial, d, pan, tilt);
    const auto [from, to] = scored(m, d);
    return std::make_pair(r.rms_px(from, to), r.mean_u_px(from, to));
  };
  const SimTrackingRun step = run(s, model, {"step:20"}, 2.5, pan, tilt);
  f.overshoot_deg = step.overshoot_deg();
  f.settling_s = step.settling_s();
  f.rms10 = rms_of({"constant:10"}).first;
  const auto c30 = rms_of({"constant:30"});
  f.rms30 = c30.first;
  f.lag30 = c30.second;
  f.sinusoid = rms_of({"sinusoid:10"}).first;
  f.random = rms_of({"random:10"}).first;
  TargetMotion still;
  still.azimuth_deg = 5.0;
  still.elevation_deg = -3.0;
  capture::SimTrackingOptions options;
  options.duration_s = 5.0;
  {
    const SimTrackingRun r = [&] {
      const double rest_pan = model.pan_servo.rest_us(), rest_tilt = model.tilt_servo.rest_us();
      if (pan) {
        capture::PixelPid pid(model, *pan, *tilt, std::nullopt, rest_pan, rest_tilt);
        return capture::run_sim_tracking(s, still, pid, model.camera, options);
      }
      capture::Tracker tracker(model, capture::TrackerOptions{}, rest_pan, rest_tilt, 0.0);
      return capture::run_sim_tracking(s, still, tracker, model.camera, options);
    }();
    f.rest = r.commands_per_s(2.0, 5.0);
  }
  const double latencies[3] = {0.04, 0.1, 0.2};
  for (int k = 0; k < 3; ++k) f.latency[k] = rms_of({"constant:20", latencies[k]}).first;
  return f;
}

void accumulate(Figures& sum, const Figures& f, double w) {
  sum.overshoot_deg += w * f.overshoot_deg;
  sum.settling_s += w * f.settling_s;
  sum.rms10 += w * f.rms10;
  sum.rms30 += w * f.rms30;
  sum.sinusoid += w * f.sinusoid;
  sum.random += w * f.random;
  sum.lag30 += w * f.lag30;
  sum.rest += w * f.rest;
  for (int k = 0; k < 3; ++k) sum.latency[k] += w * f.latency[k];
}

}  // namespace

int main(int argc, char** argv) {
  const int seeds = argc > 1 ? std::atoi(argv[1]) : 3;
  std::printf("# Tracking: pantilt's tracker against a tuned per-axis PID, %d seeds a preset\n\n", seeds);
  for (const char* preset : {"paper", "desk"}) {
    std::vector<sim::Scenario> scenarios;
    std::vector<PanTiltModel> models;
    for (int seed = 1; seed <= seeds; ++seed) {
      sim::Scenario s = sim::scenario_by_name(preset, std::uint64_t(seed));
      s.truth.camera = s.truth.camera.resized(0.5);
      const calib::Input input = pipeline::input_from_sweep(s, sim::observe_sweep(s));
      // Within the simulated board's limits, as pt_track narrows a model to its board's.
      models.push_back(device::within_board_limits(eval::method_model(eval::Method::pantilt, s, input).model,
                                                   device::ServoLimits{600, 2400, 600, 2400}));
      scenarios.push_back(s);
    }
    // The PID's gains: a grid search on seed 1 (the least mean RMS pointing error, deg).
    capture::PidGains best;
    double best_score = 1e9;
    for (const double kp : {0.1, 0.2, 0.3, 0.5, 0.8}) {
      for (const double ki : {0.0, 0.5, 1.5}) {
        for (const double kd : {0.0, 0.01}) {
          const capture::PidGains g{kp, ki, kd};
          double score = 0.0;
          for (const char* spec : {"step:20", "constant:10", "constant:30", "sinusoid:10"}) {
            const TargetMotion m = capture::target_motion(spec);
            const double d = duration_of(m);
            const SimTrackingRun r = run(scenarios[0], models[0], {spec}, d, g, g);
            const auto [from, to] = m.kind == TargetMotion::Kind::step ? std::make_pair(m.at_s, d) : scored(m, d);
            score += r.rms_deg(from, to) / 4;
          }
          if (score < best_score) {
            best_score = score;
            best = g;
          }
        }
      }
    }
    std::printf("## %s (PID gains from the grid: kp %.2f us/px, ki %.2f us/(px s), kd %.3f us s/px; its mean RMS %.3f deg)\n\n",
                preset, best.kp, best.ki, best.kd, best_score);
    Figures ours, pid;
    for (int k = 0; k < seeds; ++k) {
      accumulate(ours, figures(scenarios[std::size_t(k)], models[std::size_t(k)]), 1.0 / seeds);
      accumulate(pid, figures(scenarios[std::size_t(k)], models[std::size_t(k)], best, best), 1.0 / seeds);
    }
    const PanTiltModel& m = models[0];
    const double px_per_us = m.camera.fx * m.pan_servo.gain_rad_per_us();
    std::printf("| figure | pantilt | PID | ratio | goal |\n|---|---|---|---|---|\n");
    const auto row = [](const char* name, double a, double b, const char* goal) {
      // NaN: a step that never stays within 2 % (it oscillates).
      const auto text = [](double v) {
        char t[32];
        std::snprintf(t, sizeof t, "%.3f", v);
        return std::isfinite(v) ? std::string(t) : std::string("never");
      };
      char ratio[32] = "-";
      if (std::isfinite(a) && std::isfinite(b) && b != 0.0) std::snprintf(ratio, sizeof ratio, "%.2fx", a / b);
      std::printf("| %s | %s | %s | %s | %s |\n", name, text(a).c_str(), text(b).c_str(), ratio, goal);
    };
    row("step 20 deg: overshoot, deg", ours.overshoot_deg, pid.overshoot_deg, "< 0.5");
    row("step 20 deg: settling (2 %), s", ours.settling_s, pid.settling_s, "<= slew 0.05 + latencies 0.07 + 2 frames 0.067");
    row("10 deg/s: RMS px", ours.rms10, pid.rms10, "within 2x the detector's 0.2 px");
    row("30 deg/s: RMS px", ours.rms30, pid.rms30, "within 2x the detector's 0.2 px");
    row("30 deg/s: mean u px (lag)", ours.lag30, pid.lag30, "0");
    row("sinusoid 10 deg, 4 s: RMS px", ours.sinusoid, pid.sinusoid, "");
    row("random wander 10 deg: RMS px", ours.random, pid.random, "");
    row("still target: commands/s", ours.rest, pid.rest, "0");
    row("20 deg/s, 40 ms latency: RMS px", ours.latency[0], pid.latency[0], "no growth with latency");
    row("20 deg/s, 100 ms latency: RMS px", ours.latency[1], pid.latency[1], "no growth with latency");
    row("20 deg/s, 200 ms latency: RMS px", ours.latency[2], pid.latency[2], "no growth with latency");
    std::printf("\nFloor: a 0.5 us pulse step is %.2f px; the 2 us dead zone %.2f px; the servos settle within +-%.1f us "
                "(deadband) +- %.1f us (jitter, 1 sigma): %.2f px rms; the detector 0.2 px.\n\n",
                0.5 * px_per_us, 2.0 * px_per_us, scenarios[0].pan_behaviour.deadband_us / 2, scenarios[0].pan_behaviour.jitter_us,
                px_per_us * std::hypot(scenarios[0].pan_behaviour.deadband_us / std::sqrt(12.0), scenarios[0].pan_behaviour.jitter_us));
  }
  return 0;
}
