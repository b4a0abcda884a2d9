// pt_calibrate: both axes and both servo maps from a dataset: the 3D corners found in its
// images (pantilt::vision), or its corners.csv.
#include "pt_calibrate/calibrate_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <ctime>
#include <ostream>
#include <sstream>

#include "common/parse.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/calib/dataset_input.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/urdf.hpp"
#include "pantilt/report/calibration_report.hpp"
#include "pantilt/version.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::apps {
namespace {

/// The calibrator's input from the dataset and these corners, with the command's noise model.
calib::Input input_from(const io::Dataset& dataset, const CalibrateCommand& command, bool rgbd,
                        const std::vector<io::DatasetCorner>& corners, const std::vector<Eigen::Matrix3d>& covariances) {
  calib::NoiseModel noise;
  noise.kind = rgbd ? calib::NoiseModel::Kind::rgbd : calib::NoiseModel::Kind::isotropic;
  noise.pixel_sigma_px = command.pixel_sigma_px;
  noise.sigma_m = command.sigma_mm * 1e-3;
  return calib::input_from_dataset(dataset, corners, covariances, noise);
}

/// The corners found in the dataset's images, with the warnings for the frames skipped.
struct ImageCorners {
  vision::DatasetCorners found;
  std::vector<io::DatasetCorner> corners;
  std::vector<Eigen::Matrix3d> covariances;
};

/// " (findChessboardCornersSB in N)" when the fallback detector found the board anywhere.
std::string fallback_note(const vision::DatasetCorners& found) {
  const long fallback = std::count_if(found.frames.begin(), found.frames.end(), [](const vision::FrameCorners& f) {
    return f.detector == "findChessboardCornersSB";
  });
  return fallback > 0 ? " (findChessboardCornersSB in " + std::to_string(fallback) + ")" : "";
}

ImageCorners corners_from_images(const io::Dataset& dataset, const CalibrateCommand& command, std::ostream& err) {
  vision::CornerOptions options;
  options.mode = vision::corner_mode_from_string(command.mode);
  options.pixel_sigma_px = command.pixel_sigma_px;
  options.threads = command.threads;
  if (::isatty(STDERR_FILENO) != 0) {
    options.progress = [&err](int done, int total) {
      err << "\rpt_calibrate: finding the board in frame " << done << "/" << total << (done == total ? "\n" : "")
          << std::flush;
    };
  }
  ImageCorners result{vision::dataset_corners(dataset, options), {}, {}};
  for (const std::string& warning : result.found.warnings) err << "pt_calibrate: warning: " << warning << "\n";
  result.corners = result.found.all_corners();
  result.covariances = result.found.all_covariances();
  return result;
}

std::string now_utc() {
  const std::time_t t = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::string summary(const calib::Result& r, const calib::Input& input) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "method %s: %d frames, %d corners, RMS residual %.3f mm, %d outlier corners, %d outlier frames\n",
                calib::to_string(r.method), r.frames_used, r.corners_used, r.rms_residual_mm, r.outlier_corners,
                r.outlier_frames);
  s << line;
  const auto joint = [&](const char* name, const RotationAxis& axis, const ServoMap& servo, const ServoMap& nominal,
                         const calib::JointUncertainty& u, const Eigen::Vector3d& ideal) {
    const Eigen::Vector3d& n = axis.direction();
    const double from_ideal = rad_to_deg(std::acos(std::min(1.0, std::abs(n.dot(ideal)))));
    const bool estimated = std::isfinite(u.direction_deg);
    std::snprintf(line, sizeof line, "%-5s direction (%+.5f, %+.5f, %+.5f), %.3f deg from the camera's %s axis", name, n.x(),
                  n.y(), n.z(), from_ideal, ideal.x() != 0 ? "x" : "y");
    s << line;
    if (estimated) {
      std::snprintf(line, sizeof line, " (1-sigma %.4f deg)", u.direction_deg);
      s << line;
    }
    std::snprintf(line, sizeof line, "\n      passes %.1f mm from the optical centre, closest at (%+.1f, %+.1f, %+.1f) mm", axis.point().norm() * 1e3,
                  axis.point().x() * 1e3, axis.point().y() * 1e3, axis.point().z() * 1e3);
    s << line;
    if (estimated) {
      std::snprintf(line, sizeof line, " (1-sigma %.2f mm)", u.point_mm);
      s << line;
    }
    const double gain_change = 100.0 * (servo.gain_rad_per_us() / nominal.gain_rad_per_us() - 1.0);
    std::snprintf(line, sizeof line, "\n      servo %.5f deg/us, %+.2f %% against nominal", rad_to_deg(servo.gain_rad_per_us()), gain_change);
    s << line;
    if (std::isfinite(u.gain_pct)) {
      std::snprintf(line, sizeof line, " (1-sigma %.3f %%), backlash %.2f us", u.gain_pct, servo.backlash_us());
      s << line;
    } else {
      s << " (not estimated: the " << calib::to_string(r.method) << " method takes the angles as commanded)";
    }
    s << "\n";
  };
  joint("pan", r.model.pan_axis, r.model.pan_servo, input.rig.pan_servo, r.pan, Eigen::Vector3d::UnitY());
  joint("tilt", r.model.tilt_axis, r.model.tilt_servo, input.rig.tilt_servo, r.tilt, Eigen::Vector3d::UnitX());
  return s.str();
}

}  // namespace

int run_calibrate(const CalibrateCommand& given, std::ostream& out, std::ostream& err) {
  try {
    CalibrateCommand command = given;
    if (!command.device.empty()) {
      if (!command.dataset.empty()) throw InputError("--dataset and --device exclude each other: a live session writes --save-dataset");
      if (command.camera.empty() || command.save_dataset.empty()) {
        throw InputError("a live session (--device) needs --camera and --save-dataset");
      }
      run_live_session(command, out, err);
      command.dataset = command.save_dataset;
    } else if (command.dataset.empty()) {
      throw InputError("--dataset is needed (or --device, --camera and --save-dataset for a live session)");
    }
    calib::Options options;
    options.method = calib::method_from_string(command.method);
    if (!(command.pixel_sigma_px > 0)) throw InputError("--pixel-sigma must be positive");
    if (!(command.sigma_mm > 0)) throw InputError("--sigma-mm must be positive");
    if (command.noise != "auto" && command.noise != "rgbd" && command.noise != "isotropic") {
      throw InputError("--noise must be rgbd, isotropic or auto, not '" + command.noise + "'");
    }
    vision::corner_mode_from_string(command.mode);  // checked before the work
    io::DatasetReadOptions read_options;
    read_options.check_images = !command.corners_only;
    const io::Dataset dataset = io::read_dataset(command.dataset, read_options);
    const bool has_images = dataset.has_images();
    const bool from_images = has_images && !command.corners_only;
    if (!from_images && !dataset.has_corners) {
      throw InputError(command.dataset + (has_images ? ": --corners-only, but there is no corners.csv"
                                                     : ": frames.csv names no images and there is no corners.csv"));
    }
    if (!from_images && !command.save_corners.empty()) throw InputError("--save-corners needs the images (not --corners-only)");
    calib::Input input;
    std::string source;
    std::string corners_csv;  // --save-corners, written with the calibration
    if (from_images) {
      const ImageCorners found = corners_from_images(dataset, command, err);
      const bool rgbd = found.found.mode == vision::CornerMode::rgbd;
      input = input_from(dataset, command, rgbd, found.corners, found.covariances);
      source = "corners from the images (" + std::string(vision::to_string(found.found.mode)) + (rgbd ? ", depth" : ", PnP") +
               "): board found in " + std::to_string(found.found.frames_used) + " of " +
               std::to_string(dataset.frames.size()) + " frames" + fallback_note(found.found) + ", " +
               std::to_string(found.corners.size()) + " corners" +
               (rgbd ? ", " + std::to_string(found.found.dropped_corners) + " dropped for want of depth" : "") + "\n";
      if (!command.save_corners.empty()) corners_csv = io::format_corners(found.corners);
    } else {
      const bool depth = !dataset.frames.empty() && !dataset.frames.front().depth.empty();
      input = input_from(dataset, command, command.noise == "rgbd" || (command.noise == "auto" && depth),
                         dataset.corners, {});
      source = "corners from corners.csv\n";
    }
    const calib::Result result = calib::calibrate(input, options);

    io::Calibration calibration;
    calibration.model = result.model;
    const auto estimate = [](const calib::JointUncertainty& u) {
      return io::JointEstimate{u.direction_deg, u.point_mm, u.gain_pct};
    };
    calibration.pan = estimate(result.pan);
    calibration.tilt = estimate(result.tilt);
    calibration.fit = io::FitSummary{calib::to_string(result.method), command.dataset, now_utc(),
                                     std::string("pt_calibrate (pantilt) ") + kVersion, result.frames_used,
                                     result.corners_used, result.outlier_corners, result.outlier_frames,
                                     result.rms_residual_mm};
    const std::string text = source + summary(result, input);
    io::write_calibration(command.out, calibration);
    if (!command.report.empty()) io::write_file_atomically(command.report, text);
    if (!command.save_corners.empty()) io::write_file_atomically(command.save_corners, corners_csv);
    if (!command.urdf.empty()) io::write_file_atomically(command.urdf, io::format_urdf(result.model));
    if (!command.report_dir.empty()) {
      // The rest frame's image when there is one, else the report draws on a grey canvas.
      const io::DatasetFrame& rest = dataset.frames[std::size_t(std::max(0, dataset.rest_frame))];
      const cv::Mat rest_image = rest.color.empty() ? cv::Mat() : cv::imread((dataset.directory / rest.color).string());
      report::write_calibration_report(command.report_dir, report::draw_calibration_report(input, result, rest_image, text),
                                       text);
    }
    out << text << "wrote " << command.out << "\n";
    if (!command.report_dir.empty()) out << "wrote " << command.report_dir << "/report.png and report.txt\n";
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
