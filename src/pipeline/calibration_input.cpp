// The calibrator's input from a dataset or a simulated sweep, and the one noise-model rule
// (calibration_input.hpp).
#include "pantilt/pipeline/calibration_input.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <map>
#include <optional>
#include <string>

#include "pantilt/core/error.hpp"
#include "pantilt/render/measured_corners.hpp"

namespace pantilt::pipeline {

const char* to_string(NoiseChoice choice) {
  switch (choice) {
    case NoiseChoice::automatic: return "auto";
    case NoiseChoice::rgbd: return "rgbd";
    case NoiseChoice::isotropic: return "isotropic";
  }
  return "?";
}

NoiseChoice noise_choice_from_string(const std::string& name) {
  if (name == "auto") return NoiseChoice::automatic;
  if (name == "rgbd") return NoiseChoice::rgbd;
  if (name == "isotropic") return NoiseChoice::isotropic;
  throw InputError("unknown noise model '" + name + "': use auto, rgbd or isotropic");
}

calib::NoiseModel noise_model(const NoiseSettings& settings, bool corners_from_depth, double fx_px) {
  if (!(settings.pixel_sigma_px > 0)) throw InputError("NoiseSettings: pixel_sigma_px must be positive");
  if (!(settings.sigma_mm > 0)) throw InputError("NoiseSettings: sigma_mm must be positive");
  calib::NoiseModel noise;
  switch (settings.choice) {
    case NoiseChoice::automatic: noise.kind = calib::NoiseModel::Kind::learned; break;
    case NoiseChoice::rgbd: noise.kind = calib::NoiseModel::Kind::rgbd; break;
    case NoiseChoice::isotropic: noise.kind = calib::NoiseModel::Kind::isotropic; break;
  }
  noise.pixel_sigma_px = settings.pixel_sigma_px;
  noise.sigma_m = settings.sigma_mm * 1e-3;
  noise.fx_px = fx_px;
  // The learned model starts as rgbd's at 2 m with depth, as isotropic's without; the
  // estimate moves every part.
  noise.learned.lateral_px = settings.pixel_sigma_px;
  noise.learned.depth_m = corners_from_depth ? 1.7e-3 : settings.sigma_mm * 1e-3;
  noise.learned.lateral_m = corners_from_depth ? 0.0 : settings.sigma_mm * 1e-3;
  return noise;
}

namespace {

/// input_from_dataset's frames from corners, each filled in by `measure` (corner index, its
/// measurement) beyond its 3D position.
/// Frames without corners are left out of the input; the rest frame cannot be, and is named
/// here (the fit would only see that no frame has both rest pulses). `source`: where the
/// corners came from.
void check_rest_corners(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners, const std::string& source) {
  if (corners.empty()) {
    throw InputError(dataset.directory.string() + ": " + source + " holds no corner" +
                     (source == "corners.csv" ? " (only its header?)" : "") + ": there is nothing to calibrate from");
  }
  if (dataset.rest_frame < 0) return;
  const int rest = dataset.frames[std::size_t(dataset.rest_frame)].frame;
  if (std::none_of(corners.begin(), corners.end(), [rest](const io::DatasetCorner& c) { return c.frame == rest; })) {
    throw InputError(dataset.directory.string() + ": frame " + std::to_string(rest) +
                     ", the rest frame (both rest pulses, the world frame), has no corners in " + source +
                     ": the calibration needs the board seen there");
  }
}

template <typename Measure>
calib::Input input_from_corners(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners,
                                const calib::NoiseModel& noise, const Measure& measure) {
  const io::DatasetRig& rig = dataset.rig;
  calib::Input input;
  input.rig = rig;  // the nominal rig, without the depth unit
  input.noise = noise;
  input.noise.fx_px = rig.camera.fx;
  std::map<int, std::size_t> index_of_frame;
  std::vector<calib::Frame> all;
  for (const io::DatasetFrame& f : dataset.frames) {
    index_of_frame[f.frame] = all.size();
    calib::Frame frame;
    frame.frame = f.frame;
    frame.pan_us = f.pan_us;
    frame.tilt_us = f.tilt_us;
    frame.station = f.station;
    all.push_back(frame);
  }
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const io::DatasetCorner& c = corners[i];
    calib::CornerMeasurement corner;
    corner.row = c.row;
    corner.col = c.col;
    corner.camera_m = c.camera_m;
    measure(i, corner);
    all[index_of_frame.at(c.frame)].corners.push_back(corner);
  }
  // Per servo: where its current run of equal pulses began (-1: at power-on, at rest) and the
  // pulse before that run. A kept frame whose run began after a left-out frame gets that pulse.
  struct Run {
    double commanded_us;
    std::ptrdiff_t start = -1;
    double from_us = 0.0;
  };
  Run pan_run{rig.pan_servo.rest_us()};
  Run tilt_run{rig.tilt_servo.rest_us()};
  std::ptrdiff_t last_kept = -1;
  for (std::size_t k = 0; k < all.size(); ++k) {
    calib::Frame& f = all[k];
    const auto follow = [&](Run& run, double pulse_us, std::optional<double>& from_us) {
      if (pulse_us != run.commanded_us) run = {pulse_us, std::ptrdiff_t(k), run.commanded_us};
      if (run.start - 1 > last_kept) from_us = run.from_us;
    };
    follow(pan_run, f.pan_us, f.pan_from_us);
    follow(tilt_run, f.tilt_us, f.tilt_from_us);
    if (f.corners.empty()) continue;
    last_kept = std::ptrdiff_t(k);
    input.frames.push_back(std::move(f));
  }
  return input;
}

}  // namespace

calib::Input input_from_dataset(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners,
                                const calib::NoiseModel& noise) {
  check_rest_corners(dataset, corners, "corners.csv");
  return input_from_corners(dataset, corners, noise, [](std::size_t, calib::CornerMeasurement&) {});
}

calib::Input input_from_dataset(const io::Dataset& dataset, const vision::DatasetCorners& found,
                                const calib::NoiseModel& noise) {
  const std::vector<io::DatasetCorner> corners = found.all_corners();
  const std::vector<Eigen::Matrix3d> covariances = found.all_covariances();
  const std::vector<Eigen::Vector2d> pixels = found.all_pixels();
  const std::vector<Eigen::Matrix2d> pixel_covariances = found.all_pixel_covariances();
  const bool depth = found.mode == vision::CornerMode::rgbd;
  check_rest_corners(dataset, corners, "the corners found in the images");
  calib::Input input = input_from_corners(dataset, corners, noise, [&](std::size_t i, calib::CornerMeasurement& corner) {
    if (!covariances.empty()) corner.covariance_m2 = covariances[i];
    corner.pixel = pixels[i];
    if (!pixel_covariances.empty()) corner.pixel_covariance_px2 = pixel_covariances[i];
    if (depth) corner.depth_m = corner.camera_m.z();
  });
  input.image_pixel_sigma_px = found.image_pixel_sigma_px;
  return input;
}

calib::Input input_from_sweep(const sim::Scenario& s, const std::vector<sim::FrameObservation>& sweep,
                              SweepCorners which) {
  NoiseSettings settings;
  settings.pixel_sigma_px = std::max(s.sensor.pixel_sigma_px, 0.01);
  calib::Input input;
  input.rig = sim::nominal_rig(s);
  input.noise = noise_model(settings, s.sensor.has_depth, s.truth.camera.fx);
  for (const sim::FrameObservation& f : sweep) {
    calib::Frame frame{f.frame, f.pan_us, f.tilt_us, {}, std::nullopt, std::nullopt, f.station};
    if (which == SweepCorners::truth) {
      for (const sim::CornerObservation& c : f.corners) {
        frame.corners.push_back({c.row, c.col, c.true_camera_m, Eigen::Matrix3d::Zero(), c.true_pixel,
                                 c.has_depth ? c.true_camera_m.z() : std::numeric_limits<double>::quiet_NaN()});
      }
    } else {
      const vision::Corners3d measured = render::measured_corners(s, f);
      for (std::size_t i = 0; i < f.corners.size(); ++i) {
        frame.corners.push_back({f.corners[i].row, f.corners[i].col, measured.camera_m[i],
                                 measured.covariance_m2.empty() ? Eigen::Matrix3d::Zero().eval()
                                                                : measured.covariance_m2[i],
                                 f.corners[i].pixel,
                                 f.corners[i].has_depth ? measured.camera_m[i].z() : std::numeric_limits<double>::quiet_NaN()});
      }
    }
    input.frames.push_back(frame);
  }
  // The simulated detector's noise is known: it is what the images would predict. Noise-free
  // corners predict none that a fit could be held to.
  if (which == SweepCorners::measured && s.sensor.pixel_sigma_px > 0) input.image_pixel_sigma_px = s.sensor.pixel_sigma_px;
  return input;
}

calib::NoiseModel sensor_noise_model(const sim::Scenario& s) {
  calib::NoiseModel noise;
  noise.pixel_sigma_px = std::max(s.sensor.pixel_sigma_px, 0.01);
  noise.fx_px = s.truth.camera.fx;
  noise.learned.lateral_px = noise.pixel_sigma_px;
  noise.learned.lateral_m = 0.0;
  noise.learned.depth_m = 0.0;
  noise.learned.depth_per_m2 = 0.0;
  switch (s.sensor.depth_noise_law) {
    case sim::DepthNoise::kinect_v2: noise.kind = calib::NoiseModel::Kind::rgbd; break;
    case sim::DepthNoise::isotropic:
      noise.kind = calib::NoiseModel::Kind::isotropic;
      noise.sigma_m = sim::kIsotropicCornerSigma_m;
      break;
    case sim::DepthNoise::constant:
      noise.kind = calib::NoiseModel::Kind::learned;
      noise.learned.depth_m = sim::depth_sigma_m(sim::DepthNoise::constant, 1.0);
      break;
    case sim::DepthNoise::quadratic:
      noise.kind = calib::NoiseModel::Kind::learned;
      noise.learned.depth_per_m2 = sim::depth_sigma_m(sim::DepthNoise::quadratic, 1.0);
      break;
  }
  return noise;
}

}  // namespace pantilt::pipeline
