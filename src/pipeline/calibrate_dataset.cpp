// calibrate_dataset() and dataset_input() (calibrate_dataset.hpp): a dataset directory in;
// corners, the calibrator's input, the calibration and its record out.
#include "pantilt/pipeline/calibrate_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "pantilt/core/detail/nearest_name.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/camera_file.hpp"
#include "pantilt/pipeline/placement_forecast.hpp"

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

/// A number as a person would write it ("1e-200", "0.05", "-1").
std::string number_text(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

/// A vision call whose setup errors are told with what to do, in the interface's terms.
template <typename Work>
auto with_setup_advice(Interface interface, Work work) {
  try {
    return work();
  } catch (const vision::CornerSetupError& e) {
    switch (e.advice()) {
      case vision::CornerSetupError::Advice::colour_only:
        throw InputError(std::string(e.what()) + "; or calibrate from the colour alone (PnP) with " +
                         option_set(Option::mode, "rgb", interface));
      case vision::CornerSetupError::Advice::give_intrinsics:
        throw InputError(std::string(e.what()) + " (give them in rig.yaml or " + option_name(Option::camera_file, interface) +
                         ")");
    }
    throw;
  }
}

/// The method that calibrates: as asked for, else bundle when the corners come from the
/// images (the fit of what the camera measured, their pixels), rigid for a corners.csv.
calib::Method fit_method(const DatasetOptions& options, bool from_images) {
  return options.method.value_or(from_images ? calib::Method::bundle : calib::Method::rigid);
}

}  // namespace

IntrinsicsChoice intrinsics_choice_from_string(const std::string& name) {
  if (name == "auto") return IntrinsicsChoice::automatic;
  if (name == "fixed") return IntrinsicsChoice::fixed;
  if (name == "refine") return IntrinsicsChoice::refine;
  if (name == "estimate") return IntrinsicsChoice::estimate;
  throw InputError("unknown intrinsics choice '" + name + "': use auto, fixed, refine or estimate");
}

namespace {

/// A choice parsed by `parse`; a value it does not know is told naming the option as the
/// interface does and the values it takes.
template <typename Parse>
auto parsed(Option option, const std::string& value, const char* values, Interface interface, Parse parse) {
  try {
    return parse(value);
  } catch (const InputError&) {
    // "auto, fixed, refine or estimate" -> the names, for the nearest to a misspelt value.
    std::vector<std::string> names;
    std::string list = values;
    for (std::size_t at; (at = list.find(" or ")) != std::string::npos;) list.replace(at, 4, ", ");
    for (std::size_t begin = 0; begin < list.size();) {
      const std::size_t end = std::min(list.find(", ", begin), list.size());
      names.push_back(list.substr(begin, end - begin));
      begin = end + 2;
    }
    throw InputError(option_name(option, interface) + " must be " + values + ", not '" + value + "'" +
                     detail::did_you_mean(value, names));
  }
}

}  // namespace

DatasetOptions dataset_options(const DatasetChoices& choices) {
  const Interface interface = choices.interface;
  DatasetOptions options;
  options.interface = interface;
  if (choices.method != "auto") {
    options.method = parsed(Option::method, choices.method, "auto, bundle, rigid, refined, joint or linear", interface,
                            calib::method_from_string);
  }
  options.intrinsics =
      parsed(Option::intrinsics, choices.intrinsics, "auto, fixed, refine or estimate", interface, intrinsics_choice_from_string);
  if (choices.servo_maps != "curve" && choices.servo_maps != "line") {
    throw InputError(option_name(Option::servo_maps, interface) + " must be curve or line, not '" + choices.servo_maps + "'" +
                     detail::did_you_mean(choices.servo_maps, {"curve", "line"}));
  }
  options.fit.servo_curves = choices.servo_maps == "curve";
  options.noise.choice = parsed(Option::noise, choices.noise, "rgbd, isotropic or auto", interface, noise_choice_from_string);
  options.noise.pixel_sigma_px = choices.pixel_sigma_px;
  options.noise.sigma_mm = choices.sigma_mm;
  options.corners_only = choices.corners_only;
  options.mode = parsed(Option::mode, choices.mode, "auto, rgbd or rgb", interface, vision::corner_mode_from_string);
  options.threads = choices.threads;
  options.strict = choices.strict;
  check_options(options);
  if (!choices.camera_file.empty()) {
    if (options.intrinsics == IntrinsicsChoice::estimate) {
      throw InputError(option_set(Option::intrinsics, "estimate", interface) + " estimates the camera from the sweep alone, so " +
                       option_name(Option::camera_file, interface) + " would be ignored: " +
                       option_set(Option::intrinsics, "refine", interface) + " starts from the file and fits the camera "
                       "with the rig, " + option_set(Option::intrinsics, "fixed", interface) + " holds it");
    }
    options.camera = io::read_camera_file(choices.camera_file);
  }
  return options;
}

void check_options(const DatasetOptions& options) {
  const Interface interface = options.interface;
  // A detector's noise: from a thousandth of a pixel (none is better) to 50 px (a board found
  // that badly calibrates nothing); a corner's 3D noise from a micrometre to a metre. Beyond
  // them the whitened residuals overflow or vanish and the fit weighs nothing right.
  const double pixel_sigma = options.noise.pixel_sigma_px;
  if (!(pixel_sigma >= 1e-3 && pixel_sigma <= 50.0)) {
    throw InputError(option_name(Option::pixel_sigma, interface) + " is " + number_text(pixel_sigma) +
                     ": a corner detector's noise is 0.001 to 50 px (0.1 px for a good checkerboard detection)");
  }
  const double sigma_mm = options.noise.sigma_mm;
  if (!(sigma_mm >= 1e-3 && sigma_mm <= 1e3)) {
    throw InputError(option_name(Option::sigma_mm, interface) + " is " + number_text(sigma_mm) +
                     ": a corner's noise on each coordinate is 0.001 to 1000 mm");
  }
}

DatasetInput dataset_input(const io::Dataset& dataset, const DatasetOptions& options) {
  const bool has_images = dataset.has_images();
  DatasetInput result;
  result.from_images = has_images && !options.corners_only;
  const Interface interface = options.interface;
  if (!result.from_images && !dataset.has_corners) {
    throw InputError(dataset.directory.string() +
                     (has_images ? ": " + option_set(Option::corners_only, "", interface) + ", but there is no corners.csv"
                                 : ": frames.csv names no images and there is no corners.csv"));
  }
  if (!result.from_images) {
    if (options.intrinsics == IntrinsicsChoice::estimate) {
      throw InputError(dataset.directory.string() + ": " + option_set(Option::intrinsics, "estimate", interface) +
                       " needs the images (corners.csv holds 3D corners)");
    }
    result.corners = dataset.corners;
    result.input = input_from_dataset(dataset, result.corners,
                                      noise_model(options.noise, names_depth(dataset), dataset.rig.camera.fx));
    result.source = "corners from corners.csv";
    if (!dataset.rig.intrinsics_given) {
      result.camera_source = io::CameraSource::nominal;
      if (options.warning) {
        options.warning("rig.yaml gives no intrinsics and corners.csv needs none: the calibration records a nominal "
                        "camera (fx = the image width); aiming at a pixel other than the centre needs the real one");
      }
    }
    return result;
  }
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
    const vision::DatasetCorners first =
        with_setup_advice(interface, [&] { return vision::dataset_corners(dataset, corner_options); });
    result.estimate = with_setup_advice(interface, [&] {
      return vision::estimate_intrinsics(first, dataset.rig.board, dataset.rig.camera.width, dataset.rig.camera.height);
    });
    estimated = dataset;
    estimated.rig.camera = result.estimate->camera;
    estimated.rig.intrinsics_given = true;
    with_camera = &estimated;
    result.camera_source = io::CameraSource::estimated;
  }
  result.found = with_setup_advice(interface, [&] { return vision::dataset_corners(*with_camera, corner_options); });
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
  check_options(options);
  const Interface interface = options.interface;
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
    throw InputError(directory.string() + "/rig.yaml: its camera gives only the image size, and " +
                     option_set(Option::intrinsics, "fixed", interface) + " needs fx, fy, cx, cy (there, or from " +
                     option_name(Option::camera_file, interface) + "); or let the sweep estimate them (" +
                     option_set(Option::intrinsics, "auto", interface) + ")");
  }
  // Refined intrinsics need the bundle method, which needs the corners' pixels: checked here,
  // once, before the search.
  const bool from_images = calibration.dataset.has_images() && !options.corners_only;
  if (options.intrinsics == IntrinsicsChoice::refine && fit_method(options, from_images) != calib::Method::bundle) {
    throw InputError(option_set(Option::intrinsics, "refine", interface) + " needs " +
                     (options.method ? option_set(Option::method, "bundle", interface) +
                                           " (the other methods take the camera as given)"
                                     : std::string("the bundle method, which needs the corners' pixels: the images, not "
                                                   "corners.csv")));
  }
  if (options.camera) calibration.dataset.rig.intrinsics_given = true;
  calibration.input = dataset_input(calibration.dataset, options);
  return calibration;
}

DatasetCalibration calibrate_dataset(const std::filesystem::path& directory, const DatasetOptions& given) {
  // With strict, every warning is kept as well as told, and any is an error at the end.
  DatasetOptions options = given;
  std::vector<std::string> warnings;
  if (given.strict) {
    options.warning = [&warnings, &given](const std::string& warning) {
      warnings.push_back(warning);
      if (given.warning) given.warning(warning);
    };
  }
  DatasetCalibration calibration;
  static_cast<DatasetDetection&>(calibration) = detect_dataset(directory, options);
  calib::Options fit = options.fit;
  fit.method = fit_method(options, calibration.input.from_images);
  // Refined: when asked for, and estimated intrinsics by the method that can.
  const bool estimated = calibration.input.camera_source == io::CameraSource::estimated;
  fit.intrinsics = options.intrinsics == IntrinsicsChoice::refine || (estimated && fit.method == calib::Method::bundle)
                       ? calib::Intrinsics::refine
                       : calib::Intrinsics::fixed;
  calibration.result = calib::calibrate(calibration.input.input, fit);
  if (calibration.result.camera) {
    // A fitted camera no lens can be (folded, or beyond the pinhole by a factor 3) would be
    // refused by every reader of the file: the sweep did not tell the camera.
    if (const std::optional<PinholeCamera::Problem> problem = calibration.result.model.camera.problem()) {
      throw InputError("the camera fitted with the rig is not a lens (" + problem->field + ": " + problem->what +
                       "): the sweep's frames do not tell the camera; give its intrinsics (rig.yaml or " +
                       option_name(Option::camera_file, given.interface) + ") or add diagonal poses and placements");
    }
    FrameForecasts forecasts = forecast_frames(calibration.input.input, calibration.result, fit);
    calibration.result.camera->with_placements = std::move(forecasts.placements);
    calibration.result.camera->with_diagonals = std::move(forecasts.diagonals);
  }
  if (given.strict) {
    const std::vector<std::string> found = pipeline::warnings(calibration.result, given.interface);
    warnings.insert(warnings.end(), found.begin(), found.end());
    if (!warnings.empty()) {
      std::string message = std::to_string(warnings.size()) + " warning" + (warnings.size() > 1 ? "s" : "") + " with " +
                            option_set(Option::strict, "", given.interface) + ":";
      for (const std::string& w : warnings) message += "\n  " + w;
      throw StrictError(message, warnings);
    }
  }
  return calibration;
}

io::Calibration calibration_record(const DatasetCalibration& calibration, const std::string& tool,
                                   const std::string& date_utc) {
  const calib::Result& result = calibration.result;
  io::Calibration record;
  record.model = result.model;
  const auto estimate = [](const calib::JointUncertainty& u) {
    return io::JointEstimate{u.direction_deg, u.point_mm,         u.gain_pct,
                             u.bend_deg,      u.bend_sigma_deg,   u.settle_deg,
                             u.sweep_bow_deg, u.sweep_bow_sigma_deg, u.sweep_s_bend_deg,
                             u.sweep_s_bend_sigma_deg};
  };
  record.pan = estimate(result.pan);
  record.tilt = estimate(result.tilt);
  io::CameraEstimate camera;
  io::CameraSource source = calibration.input.camera_source;
  if (result.camera && source == io::CameraSource::given) source = io::CameraSource::refined;
  camera.source = io::to_string(source);
  if (result.camera) {
    const calib::CameraUncertainty& u = *result.camera;
    camera.sigma = std::array<double, 9>{u.fx_px,         u.fy_px,         u.cx_px,         u.cy_px,        u.distortion[0],
                                         u.distortion[1], u.distortion[2], u.distortion[3], u.distortion[4]};
    camera.sigma_projection_rms_px = u.projection.rms_px;
    camera.sigma_projection_max_px = u.projection.max_px;
    camera.covariance = u.covariance;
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
