// pt_calibrate: both axes and both servo maps from a dataset's 3D corners (corners.csv).
#include "pt_calibrate/calibrate_command.hpp"

#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <ostream>
#include <sstream>

#include "common/parse.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/version.hpp"

namespace pantilt::apps {
namespace {

calib::Input input_from(const io::Dataset& dataset, const CalibrateCommand& command) {
  const io::DatasetRig& rig = dataset.rig;
  calib::Input input;
  input.board_cols = rig.board.cols;
  input.board_rows = rig.board.rows;
  input.square_m = rig.board.square_m;
  // The nominal maps over the servos' full hobby range; the limits are the user's to narrow.
  const auto nominal = [](double rest_us, double gain) { return ServoMapd(rest_us, gain, 500.0, 2500.0); };
  input.pan_nominal = nominal(rig.servo.pan_rest_us, rig.servo.pan_gain_rad_per_us);
  input.tilt_nominal = nominal(rig.servo.tilt_rest_us, rig.servo.tilt_gain_rad_per_us);
  input.camera = rig.camera;
  const bool depth = !dataset.frames.empty() && !dataset.frames.front().depth.empty();
  const bool rgbd = command.noise == "rgbd" || (command.noise == "auto" && depth);
  input.noise.kind = rgbd ? calib::NoiseModel::Kind::rgbd : calib::NoiseModel::Kind::isotropic;
  input.noise.pixel_sigma_px = command.pixel_sigma_px;
  input.noise.sigma_m = command.sigma_mm * 1e-3;
  input.noise.fx_px = rig.camera.fx;
  std::map<int, std::size_t> index_of_frame;
  for (const io::DatasetFrame& f : dataset.frames) {
    index_of_frame[f.frame] = input.frames.size();
    input.frames.push_back({f.frame, f.pan_us, f.tilt_us, {}});
  }
  for (const io::DatasetCorner& c : dataset.corners) {
    input.frames[index_of_frame.at(c.frame)].corners.push_back({c.row, c.col, c.camera_m});
  }
  return input;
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
  const auto joint = [&](const char* name, const RotationAxisd& axis, const ServoMapd& servo, const ServoMapd& nominal,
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
      std::snprintf(line, sizeof line, " (1-sigma %.3f %%), backlash %.2f us", u.gain_pct, u.backlash_us);
      s << line;
    } else {
      s << " (not estimated: the " << calib::to_string(r.method) << " method takes the angles as commanded)";
    }
    s << "\n";
  };
  joint("pan", r.model.pan_axis, r.model.pan_servo, input.pan_nominal, r.pan, Eigen::Vector3d::UnitY());
  joint("tilt", r.model.tilt_axis, r.model.tilt_servo, input.tilt_nominal, r.tilt, Eigen::Vector3d::UnitX());
  return s.str();
}

}  // namespace

int run_calibrate(const CalibrateCommand& command, std::ostream& out, std::ostream& err) {
  try {
    calib::Options options;
    options.method = calib::method_from_string(command.method);
    io::DatasetReadOptions read_options;
    read_options.check_images = false;  // the corners are what is calibrated from here
    const io::Dataset dataset = io::read_dataset(command.dataset, read_options);
    if (!dataset.has_corners) {
      throw InputError(command.dataset + ": no corners.csv; detecting the corners in the images is not yet implemented");
    }
    if (!(command.pixel_sigma_px > 0)) throw InputError("--pixel-sigma must be positive");
    if (!(command.sigma_mm > 0)) throw InputError("--sigma-mm must be positive");
    if (command.noise != "auto" && command.noise != "rgbd" && command.noise != "isotropic") {
      throw InputError("--noise must be rgbd, isotropic or auto, not '" + command.noise + "'");
    }
    const calib::Input input = input_from(dataset, command);
    const calib::Result result = calib::calibrate(input, options);

    io::Calibration calibration;
    calibration.model = result.model;
    const auto estimate = [](const calib::JointUncertainty& u) {
      return io::JointEstimate{u.direction_deg, u.point_mm, u.gain_pct, u.backlash_us};
    };
    calibration.pan = estimate(result.pan);
    calibration.tilt = estimate(result.tilt);
    calibration.fit = io::FitSummary{calib::to_string(result.method), command.dataset, now_utc(),
                                     std::string("pt_calibrate (pantilt) ") + kVersion, result.frames_used,
                                     result.corners_used, result.outlier_corners, result.outlier_frames,
                                     result.rms_residual_mm};
    const std::string text = summary(result, input);
    io::write_calibration(command.out, calibration);
    if (!command.report.empty()) io::write_file_atomically(command.report, text);
    out << text << "wrote " << command.out << "\n";
    return kExitOk;
  } catch (const std::exception& e) {
    err << "pt_calibrate: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
