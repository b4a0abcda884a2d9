// Reads and writes the calibration file (docs/calibration-file.md) with yaml-cpp. Every value
// is checked as it is read, and every error names the file, the line and the key.
#include "pantilt/io/calibration_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <ctime>
#include <fstream>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/number_format.hpp"
#include "yaml_reader.hpp"

namespace pantilt::io {
namespace {

RotationAxis read_axis(const YamlReader& reader, const YAML::Node& joint, const std::string& name) {
  const Eigen::Vector3d direction = reader.vector3(joint, name, "direction");
  const double length = direction.norm();
  if (std::abs(length - 1.0) > 1e-3) {
    std::ostringstream what;
    what << "has length " << length << "; it must be a unit vector (within 1e-3)";
    reader.fail(joint["direction"], name + ".direction", what.str());
  }
  const Eigen::Vector3d point = reader.vector3(joint, name, "point_m");
  if (!(point.norm() <= 10.0)) {
    reader.fail(joint["point_m"], name + ".point_m",
                "is " + std::to_string(point.norm()) + " m from the camera; a rig's axis passes within 10 m of it");
  }
  return RotationAxis(direction, point);
}

ServoMap read_servo(const YamlReader& reader, const YAML::Node& joint, const std::string& name) {
  const std::string pulses = "us: the pulses a file may hold (a hobby servo takes 500..2500)";
  const double rest_us = reader.number_within(joint, name, "rest_us", kPulseLowest_us, kPulseHighest_us, pulses);
  const double gain = reader.number(joint, name, "gain_rad_per_us");
  const double min_us = reader.number_within(joint, name, "min_us", kPulseLowest_us, kPulseHighest_us, pulses);
  const double max_us = reader.number_within(joint, name, "max_us", kPulseLowest_us, kPulseHighest_us, pulses);
  if (!(gain > 0.0)) {
    std::ostringstream what;
    what << "is " << gain
         << "; it must be positive (a larger pulse turns the camera positively about "
            "'direction': flip the direction instead of the gain)";
    reader.fail(joint["gain_rad_per_us"], name + ".gain_rad_per_us", what.str());
  }
  reader.number_within(joint, name, "gain_rad_per_us", 0.0, kGainMax_rad_per_us, kGainRange);
  if (!(min_us < max_us)) {
    std::ostringstream what;
    what << min_us << " must be below max_us " << max_us;
    reader.fail(joint["min_us"], name + ".min_us", what.str());
  }
  if (rest_us < min_us || rest_us > max_us) {
    std::ostringstream what;
    what << rest_us << " is outside the limits [" << min_us << ", " << max_us << "]";
    reader.fail(joint["rest_us"], name + ".rest_us", what.str());
  }
  const double backlash_us = joint["backlash_us"] ? reader.number(joint, name, "backlash_us") : 0.0;
  if (!(backlash_us >= 0.0 && backlash_us < (max_us - min_us) / 4)) {
    std::ostringstream what;
    what << backlash_us << " must be at least 0 and below a quarter of the range " << (max_us - min_us) << " us";
    reader.fail(joint["backlash_us"], name + ".backlash_us", what.str());
  }
  const ServoMap map(rest_us, gain, min_us, max_us, backlash_us);
  if (!joint["calibrated_us"]) {  // older files, nominal maps
    if (joint["curve"]) {
      reader.fail(joint["curve"], name + ".curve", "a curve needs the calibrated range it covers (calibrated_us)");
    }
    return map;
  }
  const std::vector<double> range = reader.numbers(joint, name, "calibrated_us", 2);
  if (!(range[0] <= range[1])) {
    std::ostringstream what;
    what << range[0] << ".." << range[1] << " must rise (the lowest and highest pulse the calibration saw)";
    reader.fail(joint["calibrated_us"], name + ".calibrated_us", what.str());
  }
  const ServoMap calibrated = map.with_calibrated_range(range[0], range[1]);
  if (!joint["curve"]) return calibrated;  // a straight map
  const YAML::Node curve_node = reader.map(joint, name, "curve");
  const std::string curve_name = name + ".curve";
  ServoCurve curve;
  curve.scale_us = reader.positive_number(curve_node, curve_name, "scale_us");
  const YAML::Node coefficients = curve_node["coefficients_rad"];
  if (!coefficients || !coefficients.IsSequence() || coefficients.size() == 0) {
    reader.fail(coefficients ? coefficients : curve_node, curve_name + ".coefficients_rad",
                "must be a list of numbers (the terms of degree 2, 3, ...; docs/calibration-file.md)");
  }
  curve.coefficients_rad = reader.numbers(curve_node, curve_name, "coefficients_rad", coefficients.size());
  try {
    const ServoMap bent = calibrated.with_curve(curve);
    if (!curve_node["beyond_slopes_rad_per_us"]) return bent;  // older files: the end slopes
    const std::vector<double> beyond = reader.numbers(curve_node, curve_name, "beyond_slopes_rad_per_us", 2);
    if (!(beyond[0] > 0.0 && beyond[1] > 0.0)) {
      reader.fail(curve_node["beyond_slopes_rad_per_us"], curve_name + ".beyond_slopes_rad_per_us",
                  "must be two positive slopes (below and above the calibrated range: the map rises)");
    }
    return bent.with_beyond_slopes(beyond[0], beyond[1]);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string prefix = "ServoMap: ";
    reader.fail(curve_node, curve_name, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  }
}

void emit_vector(YAML::Emitter& out, const Eigen::Vector3d& v) {
  out << YAML::Flow << YAML::BeginSeq << shortest_decimal(v.x()) << shortest_decimal(v.y()) << shortest_decimal(v.z()) << YAML::EndSeq;
}

void emit_joint(YAML::Emitter& out, const char* name, const RotationAxis& axis, const ServoMap& servo,
                const std::optional<JointEstimate>& estimate) {
  out << YAML::Key << name << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "direction" << YAML::Value;
  emit_vector(out, axis.direction());
  out << YAML::Key << "point_m" << YAML::Value;
  emit_vector(out, axis.point());
  out << YAML::Key << "rest_us" << YAML::Value << shortest_decimal(servo.rest_us());
  out << YAML::Key << "gain_rad_per_us" << YAML::Value << shortest_decimal(servo.gain_rad_per_us());
  out << YAML::Key << "min_us" << YAML::Value << shortest_decimal(servo.min_us());
  out << YAML::Key << "max_us" << YAML::Value << shortest_decimal(servo.max_us());
  if (servo.backlash_us() > 0.0) out << YAML::Key << "backlash_us" << YAML::Value << shortest_decimal(servo.backlash_us());
  if (std::isfinite(servo.calibrated_low_us())) {
    out << YAML::Key << "calibrated_us" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << shortest_decimal(servo.calibrated_low_us()) << shortest_decimal(servo.calibrated_high_us()) << YAML::EndSeq;
  }
  if (!servo.curve().empty()) {
    out << YAML::Key << "curve" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "scale_us" << YAML::Value << shortest_decimal(servo.curve().scale_us);
    out << YAML::Key << "coefficients_rad" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const double c : servo.curve().coefficients_rad) out << shortest_decimal(c);
    out << YAML::EndSeq;
    const auto [below, above] = servo.beyond_slopes_rad_per_us();
    out << YAML::Key << "beyond_slopes_rad_per_us" << YAML::Value << YAML::Flow << YAML::BeginSeq << shortest_decimal(below)
        << shortest_decimal(above) << YAML::EndSeq;
    out << YAML::EndMap;
  }
  if (estimate) {
    const auto optional_number = [&](const char* key, double value) {
      if (std::isfinite(value)) out << YAML::Key << key << YAML::Value << shortest_decimal(value);
    };
    optional_number("sigma_direction_deg", estimate->sigma_direction_deg);
    optional_number("sigma_point_mm", estimate->sigma_point_mm);
    optional_number("sigma_gain_pct", estimate->sigma_gain_pct);
    if (!servo.curve().empty()) {
      optional_number("bend_deg", estimate->bend_deg);
      optional_number("sigma_bend_deg", estimate->sigma_bend_deg);
    }
    optional_number("sigma_settle_deg", estimate->sigma_settle_deg);
    if (estimate->sigma_sweep_bow_deg > 0.0 && estimate->sigma_sweep_s_bend_deg > 0.0) {
      optional_number("sweep_bow_deg", estimate->sweep_bow_deg);
      optional_number("sigma_sweep_bow_deg", estimate->sigma_sweep_bow_deg);
      optional_number("sweep_s_bend_deg", estimate->sweep_s_bend_deg);
      optional_number("sigma_sweep_s_bend_deg", estimate->sigma_sweep_s_bend_deg);
    }
  }
  out << YAML::EndMap;
}

/// A 1-sigma value: a number, never below 0 (aiming squares it into its predicted error, so a
/// sign typed by mistake would pass unseen).
double sigma_value(const YamlReader& reader, const YAML::Node& parent, const std::string& name, const char* key) {
  return reader.number_within(parent, name, key, 0.0, HUGE_VAL, "a 1-sigma is not negative");
}

std::optional<JointEstimate> read_estimate(const YamlReader& reader, const YAML::Node& joint, const std::string& name) {
  if (!joint["sigma_direction_deg"] && !joint["sigma_point_mm"] && !joint["sigma_gain_pct"]) {
    return std::nullopt;
  }
  JointEstimate e;
  const auto optional_sigma = [&](const char* key) {
    return joint[key] ? sigma_value(reader, joint, name, key) : std::nan("");
  };
  e.sigma_direction_deg = optional_sigma("sigma_direction_deg");
  e.sigma_point_mm = optional_sigma("sigma_point_mm");
  e.sigma_gain_pct = optional_sigma("sigma_gain_pct");
  e.bend_deg = joint["bend_deg"] ? reader.number(joint, name, "bend_deg") : std::nan("");  // signed
  e.sigma_bend_deg = optional_sigma("sigma_bend_deg");
  e.sigma_settle_deg = optional_sigma("sigma_settle_deg");
  const auto optional_bend = [&](const char* key) { return joint[key] ? reader.number(joint, name, key) : std::nan(""); };
  e.sweep_bow_deg = optional_bend("sweep_bow_deg");  // signed
  e.sigma_sweep_bow_deg = optional_sigma("sigma_sweep_bow_deg");
  e.sweep_s_bend_deg = optional_bend("sweep_s_bend_deg");
  e.sigma_sweep_s_bend_deg = optional_sigma("sigma_sweep_s_bend_deg");
  return e;
}

constexpr std::array<const char*, 9> kCameraSigmaKeys{"sigma_fx_px", "sigma_fy_px", "sigma_cx_px", "sigma_cy_px",
                                                     "sigma_k1",    "sigma_k2",    "sigma_p1",    "sigma_p2",
                                                     "sigma_k3"};

std::optional<CameraEstimate> read_camera_estimate(const YamlReader& reader, const YAML::Node& root) {
  const YAML::Node camera = root["camera"];
  if (!camera["source"]) return std::nullopt;
  CameraEstimate estimate;
  estimate.source = reader.string(camera, "camera", "source");
  try {
    camera_source_from_string(estimate.source);
  } catch (const InputError&) {
    reader.fail(camera["source"], "camera.source", "'" + estimate.source + "': it is given, refined, estimated or nominal");
  }
  if (camera["sigma_fx_px"]) {
    std::array<double, 9> sigma{};
    for (std::size_t i = 0; i < sigma.size(); ++i) sigma[i] = sigma_value(reader, camera, "camera", kCameraSigmaKeys[i]);
    estimate.sigma = sigma;
    for (const auto& [key, value] : {std::pair{"sigma_projection_rms_px", &estimate.sigma_projection_rms_px},
                                     std::pair{"sigma_projection_max_px", &estimate.sigma_projection_max_px}}) {
      if (camera[key]) *value = sigma_value(reader, camera, "camera", key);
    }
  }
  if (camera["covariance"]) {
    const std::vector<double> numbers = reader.numbers(camera, "camera", "covariance", 81);
    const Eigen::Matrix<double, 9, 9> covariance = Eigen::Map<const Eigen::Matrix<double, 9, 9, Eigen::RowMajor>>(numbers.data());
    // A covariance: symmetric, no negative variance (each checked against the diagonal's scale).
    for (Eigen::Index i = 0; i < 9; ++i) {
      if (!(covariance(i, i) >= 0)) {
        reader.fail(camera["covariance"], "camera.covariance",
                    "its diagonal entry " + std::to_string(i + 1) + " is below 0: a variance cannot be");
      }
      for (Eigen::Index j = 0; j < i; ++j) {
        const double scale = std::sqrt(covariance(i, i) * covariance(j, j));
        if (!(std::abs(covariance(i, j) - covariance(j, i)) <= 1e-9 * scale + 1e-300) ||
            !(std::abs(covariance(i, j)) <= scale * (1 + 1e-9) + 1e-300)) {
          reader.fail(camera["covariance"], "camera.covariance",
                      "rows " + std::to_string(j + 1) + " and " + std::to_string(i + 1) +
                          " are not those of a covariance (it must be symmetric, each correlation within -1..1)");
        }
      }
    }
    estimate.covariance = covariance;
  }
  return estimate;
}

std::optional<FitSummary> read_fit(const YamlReader& reader, const YAML::Node& root) {
  if (!root["fit"]) return std::nullopt;
  const YAML::Node node = reader.map(root, "", "fit");
  FitSummary fit;
  fit.method = reader.string(node, "fit", "method");
  fit.dataset = node["dataset"] ? reader.string(node, "fit", "dataset") : "";
  fit.date = node["date"] ? reader.string(node, "fit", "date") : "";
  fit.tool = node["tool"] ? reader.string(node, "fit", "tool") : "";
  fit.frames = int(reader.number(node, "fit", "frames"));
  fit.corners = int(reader.number(node, "fit", "corners"));
  fit.outlier_corners = int(reader.number(node, "fit", "outlier_corners"));
  fit.outlier_frames = int(reader.number(node, "fit", "outlier_frames"));
  fit.rms_residual_mm = reader.number(node, "fit", "rms_residual_mm");
  if (node["rms_residual_px"]) fit.rms_residual_px = reader.number(node, "fit", "rms_residual_px");
  if (node["noise"]) fit.noise = reader.string(node, "fit", "noise");
  if (node["noise_learned"]) {
    const YAML::Node learned = reader.map(node, "fit", "noise_learned");
    const auto part = [&](const char* key) {
      return reader.number_within(learned, "fit.noise_learned", key, 0.0, 1e6, "a noise sigma of 0 to 1e6");
    };
    LearnedNoise n;
    n.lateral_px = part("lateral_px");
    n.sigma_lateral_px = part("sigma_lateral_px");
    n.lateral_mm = part("lateral_mm");
    n.sigma_lateral_mm = part("sigma_lateral_mm");
    n.depth_mm = part("depth_mm");
    n.sigma_depth_mm = part("sigma_depth_mm");
    n.depth_mm_per_m2 = part("depth_mm_per_m2");
    n.sigma_depth_mm_per_m2 = part("sigma_depth_mm_per_m2");
    n.fits = reader.positive_integer(learned, "fit.noise_learned", "fits", 100);
    fit.learned_noise = n;
  }
  return fit;
}

}  // namespace

Calibration parse_calibration(const std::string& yaml_text, const std::string& source_name) {
  const YamlReader reader(source_name);
  const YAML::Node root = reader.load(yaml_text);
  reader.expect_format(root, kCalibrationFormat);
  Calibration calibration;
  calibration.model.camera = read_camera(reader, root);
  calibration.camera = read_camera_estimate(reader, root);
  const YAML::Node pan = reader.map(root, "", "pan");
  const YAML::Node tilt = reader.map(root, "", "tilt");
  calibration.model.pan_axis = read_axis(reader, pan, "pan");
  calibration.model.pan_servo = read_servo(reader, pan, "pan");
  calibration.model.tilt_axis = read_axis(reader, tilt, "tilt");
  calibration.model.tilt_servo = read_servo(reader, tilt, "tilt");
  calibration.pan = read_estimate(reader, pan, "pan");
  calibration.tilt = read_estimate(reader, tilt, "tilt");
  calibration.fit = read_fit(reader, root);
  if (calibration.model.pan_axis.direction().cross(calibration.model.tilt_axis.direction()).norm() < 1e-3) {
    reader.fail(tilt["direction"], "tilt.direction", "is parallel to pan.direction; the two axes must differ");
  }
  return calibration;
}

const char* to_string(CameraSource source) {
  switch (source) {
    case CameraSource::given: return "given";
    case CameraSource::refined: return "refined";
    case CameraSource::estimated: return "estimated";
    case CameraSource::nominal: return "nominal";
  }
  return "?";
}

CameraSource camera_source_from_string(const std::string& name) {
  for (const CameraSource s : {CameraSource::given, CameraSource::refined, CameraSource::estimated, CameraSource::nominal}) {
    if (name == to_string(s)) return s;
  }
  throw InputError("the camera's source '" + name + "': it is given, refined, estimated or nominal");
}

std::string utc_timestamp() {
  const std::time_t t = std::time(nullptr);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
  return text;
}

std::optional<ModelUncertainty> model_uncertainty(const Calibration& calibration) {
  if (!calibration.pan && !calibration.tilt) return std::nullopt;
  const auto joint = [](const std::optional<JointEstimate>& e) {
    if (!e) return JointSigma{};
    JointSigma sigma =
        joint_sigma(e->sigma_direction_deg, e->sigma_point_mm, e->sigma_gain_pct, e->sigma_bend_deg, e->sigma_settle_deg);
    sigma.sweep = sweep_bends(e->sweep_bow_deg, e->sigma_sweep_bow_deg, e->sweep_s_bend_deg, e->sigma_sweep_s_bend_deg);
    return sigma;
  };
  ModelUncertainty u{joint(calibration.pan), joint(calibration.tilt), {}};
  if (calibration.camera && calibration.camera->sigma) {
    const std::array<double, 9>& s = *calibration.camera->sigma;
    u.camera = camera_sigma(s[0], s[1], s[2], s[3]);
    u.camera.covariance = calibration.camera->covariance;
  }
  return u;
}

Calibration read_calibration(const std::filesystem::path& path) {
  return parse_calibration(read_text_file(path), path.string());
}

std::string format_calibration(const Calibration& calibration) {
  const PanTiltModel& model = calibration.model;
  YAML::Emitter out;
  out << YAML::Comment(
      "pantilt calibration. Frames: OpenCV camera axes (x right, y down, z forward); the world "
      "is the camera at rest. Units: metres, radians, microseconds. A larger pulse turns the "
      "camera positively (right-hand rule) about each direction.");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kCalibrationFormat;
  out << YAML::Key << "camera" << YAML::Value;
  std::vector<std::pair<std::string, double>> sigmas;
  if (calibration.camera && calibration.camera->sigma) {
    for (std::size_t i = 0; i < kCameraSigmaKeys.size(); ++i) sigmas.emplace_back(kCameraSigmaKeys[i], (*calibration.camera->sigma)[i]);
    for (const auto& [key, value] : {std::pair{"sigma_projection_rms_px", calibration.camera->sigma_projection_rms_px},
                                     std::pair{"sigma_projection_max_px", calibration.camera->sigma_projection_max_px}}) {
      if (std::isfinite(value)) sigmas.emplace_back(key, value);
    }
  }
  std::vector<std::pair<std::string, std::vector<double>>> sequences;
  if (calibration.camera && calibration.camera->covariance) {
    const Eigen::Matrix<double, 9, 9, Eigen::RowMajor> rows = *calibration.camera->covariance;
    sequences.emplace_back("covariance", std::vector<double>(rows.data(), rows.data() + 81));
  }
  emit_camera(out, model.camera, sigmas, calibration.camera ? calibration.camera->source : "", sequences);
  emit_joint(out, "pan", model.pan_axis, model.pan_servo, calibration.pan);
  emit_joint(out, "tilt", model.tilt_axis, model.tilt_servo, calibration.tilt);
  if (calibration.fit) {
    const FitSummary& fit = *calibration.fit;
    out << YAML::Key << "fit" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "method" << YAML::Value << fit.method;
    out << YAML::Key << "dataset" << YAML::Value << fit.dataset;
    // Quoted: an ISO 8601 date would read back as a timestamp in YAML 1.1 readers (PyYAML).
    out << YAML::Key << "date" << YAML::Value << YAML::DoubleQuoted << fit.date;
    out << YAML::Key << "tool" << YAML::Value << fit.tool;
    out << YAML::Key << "frames" << YAML::Value << fit.frames;
    out << YAML::Key << "corners" << YAML::Value << fit.corners;
    out << YAML::Key << "outlier_corners" << YAML::Value << fit.outlier_corners;
    out << YAML::Key << "outlier_frames" << YAML::Value << fit.outlier_frames;
    out << YAML::Key << "rms_residual_mm" << YAML::Value << shortest_decimal(fit.rms_residual_mm);
    if (fit.rms_residual_px) out << YAML::Key << "rms_residual_px" << YAML::Value << shortest_decimal(*fit.rms_residual_px);
    if (!fit.noise.empty()) out << YAML::Key << "noise" << YAML::Value << fit.noise;
    if (fit.learned_noise) {
      const LearnedNoise& n = *fit.learned_noise;
      out << YAML::Key << "noise_learned" << YAML::Value << YAML::BeginMap;
      out << YAML::Key << "fits" << YAML::Value << n.fits;
      for (const auto& [key, value] : {std::pair{"lateral_px", n.lateral_px}, {"sigma_lateral_px", n.sigma_lateral_px},
                                       {"lateral_mm", n.lateral_mm}, {"sigma_lateral_mm", n.sigma_lateral_mm},
                                       {"depth_mm", n.depth_mm}, {"sigma_depth_mm", n.sigma_depth_mm},
                                       {"depth_mm_per_m2", n.depth_mm_per_m2},
                                       {"sigma_depth_mm_per_m2", n.sigma_depth_mm_per_m2}}) {
        out << YAML::Key << key << YAML::Value << shortest_decimal(value);
      }
      out << YAML::EndMap;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  // The directive cv2.FileStorage needs to take the file for YAML (it reads the rest as it
  // is), in the spelling PyYAML and yaml-cpp accept too (OpenCV's own `%YAML:1.0` is not).
  return "%YAML 1.0\n---\n" + std::string(out.c_str()) + "\n";
}

void write_calibration(const std::filesystem::path& path, const Calibration& calibration) {
  write_file_atomically(path, format_calibration(calibration));
}

}  // namespace pantilt::io
