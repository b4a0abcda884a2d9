// calibrate_dataset() and dataset_input() (calibrate_dataset.hpp): a dataset directory in;
// corners, the calibrator's input, the calibration and its record out.
#include "pantilt/pipeline/calibrate_dataset.hpp"

#include <algorithm>
#include <cstdio>

#include "pantilt/core/error.hpp"
#include "pantilt/io/camera_file.hpp"

namespace pantilt::pipeline {
namespace {

/// " (findChessboardCornersSB in N)" when the fallback detector found the board anywhere.
std::string fallback_note(const vision::DatasetCorners& found) {
  const long fallback = std::count_if(found.frames.begin(), found.frames.end(), [](const vision::FrameCorners& f) {
    return f.detector == "findChessboardCornersSB";
  });
  return fallback > 0 ? " (findChessboardCornersSB in " + std::to_string(fallback) + ")" : "";
}

/// Whether corners.csv's corners came from a depth camera: frames.csv names depth images (its
/// first frame does).
bool names_depth(const io::Dataset& dataset) { return !dataset.frames.empty() && !dataset.frames.front().depth.empty(); }

/// Whether the intrinsics are estimated from the sweep: asked for, or not given.
bool estimates_intrinsics(const io::Dataset& dataset, const DatasetOptions& options) {
  return options.intrinsics == IntrinsicsChoice::estimate ||
         (options.intrinsics != IntrinsicsChoice::fixed && !dataset.rig.intrinsics_given);
}

}  // namespace

IntrinsicsChoice intrinsics_choice_from_string(const std::string& name) {
  if (name == "auto") return IntrinsicsChoice::automatic;
  if (name == "fixed") return IntrinsicsChoice::fixed;
  if (name == "refine") return IntrinsicsChoice::refine;
  if (name == "estimate") return IntrinsicsChoice::estimate;
  throw InputError("--intrinsics must be auto, fixed, refine or estimate, not '" + name + "'");
}

DatasetOptions dataset_options(const DatasetChoices& choices) {
  DatasetOptions options;
  if (choices.method != "auto") options.method = calib::method_from_string(choices.method);
  options.intrinsics = intrinsics_choice_from_string(choices.intrinsics);
  if (choices.servo_maps != "curve" && choices.servo_maps != "line") {
    throw InputError("--servo-maps must be curve or line, not '" + choices.servo_maps + "'");
  }
  options.fit.servo_curves = choices.servo_maps == "curve";
  options.noise.choice = noise_choice_from_string(choices.noise);
  options.noise.pixel_sigma_px = choices.pixel_sigma_px;
  options.noise.sigma_mm = choices.sigma_mm;
  options.corners_only = choices.corners_only;
  options.mode = vision::corner_mode_from_string(choices.mode);
  options.threads = choices.threads;
  if (!choices.camera_file.empty()) options.camera = io::read_camera_file(choices.camera_file);
  return options;
}

DatasetInput dataset_input(const io::Dataset& dataset, const DatasetOptions& options) {
  const bool has_images = dataset.has_images();
  DatasetInput result;
  result.from_images = has_images && !options.corners_only;
  if (!result.from_images && !dataset.has_corners) {
    throw InputError(dataset.directory.string() + (has_images ? ": --corners-only, but there is no corners.csv"
                                                              : ": frames.csv names no images and there is no corners.csv"));
  }
  if (!result.from_images) {
    if (options.intrinsics == IntrinsicsChoice::estimate) {
      throw InputError(dataset.directory.string() + ": --intrinsics estimate needs the images (corners.csv holds 3D corners)");
    }
    result.corners = dataset.corners;
    result.input = input_from_dataset(dataset, result.corners,
                                      noise_model(options.noise, names_depth(dataset), dataset.rig.camera.fx));
    result.source = "corners from corners.csv";
    if (!dataset.rig.intrinsics_given) {
      result.camera_source = "nominal";
      if (options.warning) {
        options.warning("rig.yaml gives no intrinsics and corners.csv needs none: the calibration records a nominal "
                        "camera (fx = the image width); aiming at a pixel other than the centre needs the real one");
      }
    }
    return result;
  }
  // Checked before the long search.
  noise_model(options.noise, false, dataset.rig.camera.fx);
  vision::CornerOptions corner_options;
  corner_options.mode = options.mode;
  corner_options.pixel_sigma_px = options.noise.pixel_sigma_px;
  corner_options.threads = options.threads;
  corner_options.progress = options.progress;
  // Intrinsics to estimate: the board's pixels from a first search (their 3D from the
  // nominal camera is not used), Zhang's method on them, then the search with that camera.
  io::Dataset estimated;
  const io::Dataset* with_camera = &dataset;
  if (estimates_intrinsics(dataset, options)) {
    const vision::DatasetCorners first = vision::dataset_corners(dataset, corner_options);
    result.estimate = vision::estimate_intrinsics(first, dataset.rig.board, dataset.rig.camera.width, dataset.rig.camera.height);
    estimated = dataset;
    estimated.rig.camera = result.estimate->camera;
    estimated.rig.intrinsics_given = true;
    with_camera = &estimated;
    result.camera_source = "estimated";
  }
  result.found = vision::dataset_corners(*with_camera, corner_options);
  if (options.warning) {
    for (const std::string& warning : result.found.warnings) options.warning(warning);
  }
  result.corners = result.found.all_corners();
  const bool rgbd = result.found.mode == vision::CornerMode::rgbd;
  result.input = input_from_dataset(*with_camera, result.found, noise_model(options.noise, rgbd, with_camera->rig.camera.fx));
  result.source = "corners from the images (" + std::string(vision::to_string(result.found.mode)) +
                  (rgbd ? ", depth" : ", PnP") + "): board found in " + std::to_string(result.found.frames_used) +
                  " of " + std::to_string(dataset.frames.size()) + " frames" + fallback_note(result.found) + ", " +
                  std::to_string(result.corners.size()) + " corners" +
                  (rgbd ? ", " + std::to_string(result.found.dropped_corners) + " dropped for want of depth" : "");
  if (result.estimate) {
    char text[160];
    std::snprintf(text, sizeof text, "; intrinsics estimated from %d frames by calibrateCamera (RMS %.3f px)",
                  result.estimate->frames, result.estimate->rms_reprojection_px);
    result.source += text;
  }
  return result;
}

DatasetDetection detect_dataset(const std::filesystem::path& directory, const DatasetOptions& options) {
  noise_model(options.noise, false, 1.0);  // checked before the work
  io::DatasetReadOptions read_options;
  read_options.check_images = !options.corners_only;
  DatasetDetection calibration;
  calibration.dataset = io::read_dataset(directory, read_options);
  if (options.camera) {
    const PinholeCamera& given = *options.camera;
    const PinholeCamera& rig = calibration.dataset.rig.camera;
    if (given.width != rig.width || given.height != rig.height) {
      throw InputError("the camera file's image is " + std::to_string(given.width) + " x " + std::to_string(given.height) +
                       " pixels, but rig.yaml's camera (and its images) " + std::to_string(rig.width) + " x " +
                       std::to_string(rig.height) + ": intrinsics hold for one image size only");
    }
    calibration.dataset.rig.camera = given;
  }
  const bool given = calibration.dataset.rig.intrinsics_given || options.camera;
  if (options.intrinsics == IntrinsicsChoice::fixed && !given) {
    throw InputError(directory.string() + "/rig.yaml: its camera gives only the image size, and --intrinsics fixed needs "
                     "fx, fy, cx, cy (there, or from --camera-file); or let the sweep estimate them (--intrinsics auto)");
  }
  if (options.intrinsics == IntrinsicsChoice::refine && options.method && *options.method != calib::Method::bundle) {
    throw InputError("--intrinsics refine needs --method bundle (the other methods take the camera as given)");
  }
  if (options.camera) calibration.dataset.rig.intrinsics_given = true;
  calibration.input = dataset_input(calibration.dataset, options);
  return calibration;
}

DatasetCalibration calibrate_dataset(const std::filesystem::path& directory, const DatasetOptions& options) {
  DatasetCalibration calibration;
  static_cast<DatasetDetection&>(calibration) = detect_dataset(directory, options);
  calib::Options fit = options.fit;
  fit.method = options.method.value_or(calibration.input.from_images ? calib::Method::bundle : calib::Method::rigid);
  if (options.intrinsics == IntrinsicsChoice::refine && fit.method != calib::Method::bundle) {
    throw InputError("--intrinsics refine needs the bundle method, which needs the corners' pixels: the images, not "
                     "corners.csv");
  }
  // Refined: when asked for, and estimated intrinsics by the method that can.
  const bool estimated = calibration.input.camera_source == "estimated";
  fit.intrinsics = options.intrinsics == IntrinsicsChoice::refine || (estimated && fit.method == calib::Method::bundle)
                       ? calib::Intrinsics::refine
                       : calib::Intrinsics::fixed;
  calibration.result = calib::calibrate(calibration.input.input, fit);
  return calibration;
}

io::Calibration calibration_record(const DatasetCalibration& calibration, const std::string& tool,
                                   const std::string& date_utc) {
  const calib::Result& result = calibration.result;
  io::Calibration record;
  record.model = result.model;
  const auto estimate = [](const calib::JointUncertainty& u) {
    return io::JointEstimate{u.direction_deg, u.point_mm, u.gain_pct, u.bend_deg, u.bend_sigma_deg};
  };
  record.pan = estimate(result.pan);
  record.tilt = estimate(result.tilt);
  io::CameraEstimate camera;
  camera.source = calibration.input.camera_source;
  if (result.camera) {
    const calib::CameraUncertainty& u = *result.camera;
    if (camera.source == "given") camera.source = "refined";
    camera.sigma = std::array<double, 9>{u.fx_px,         u.fy_px,         u.cx_px,         u.cy_px,        u.distortion[0],
                                         u.distortion[1], u.distortion[2], u.distortion[3], u.distortion[4]};
  }
  record.camera = camera;
  record.fit = io::FitSummary{calib::to_string(result.method), calibration.dataset.directory.string(), date_utc, tool,
                              result.frames_used, result.corners_used, result.outlier_corners, result.outlier_frames,
                              result.rms_residual_mm, std::nullopt, calib::noise_name(calibration.input.input, result),
                              std::nullopt};
  if (result.learned_noise) {
    const calib::NoiseComponents& c = result.learned_noise->components;
    const calib::NoiseComponents& s = result.learned_noise->sigma;
    record.fit->learned_noise = io::LearnedNoise{c.lateral_px,         s.lateral_px,        c.lateral_m * 1e3,
                                                 s.lateral_m * 1e3,    c.depth_m * 1e3,      s.depth_m * 1e3,
                                                 c.depth_per_m2 * 1e3, s.depth_per_m2 * 1e3, result.learned_noise->fits};
  }
  if (result.method == calib::Method::bundle) record.fit->rms_residual_px = result.rms_residual_px;
  return record;
}

}  // namespace pantilt::pipeline
