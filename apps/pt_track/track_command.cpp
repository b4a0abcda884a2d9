// pt_track: keeps a target on a chosen pixel (pantilt::capture's Tracker, or the hobby PID
// baseline), on a board and camera, or on the synthetic rig with a simulated clock.
#include "pt_track/track_command.hpp"

#include <cmath>
#include <cstdio>
#include <istream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>
#include <sstream>

#include "common/parse.hpp"
#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/capture/targets.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/sim/presets.hpp"

namespace pantilt::apps {

std::atomic<bool> track_interrupted{false};

namespace {

/// The end of the user's detections on stdin: tracking stops there.
struct EndOfInput {};

/// --target json: each frame is a line of the user's detector on stdin (targets.hpp's
/// grammar), stamped with its time_s or, without one, its arrival less the camera latency.
class JsonLinesCamera : public capture::Camera {
 public:
  explicit JsonLinesCamera(std::istream& in) : in_(in) {}
  capture::CapturedFrame grab() override {
    std::string line;
    if (!std::getline(in_, line)) throw EndOfInput{};
    ++line_;
    last_ = capture::parse_detection_line(line, "stdin:" + std::to_string(line_));
    capture::CapturedFrame frame;
    frame.time_s = last_.time_s;
    return frame;
  }
  bool has_depth() const override { return false; }
  std::string description() const override { return "detections on stdin (JSON lines)"; }
  capture::Detector detector() const {
    return [this](const capture::CapturedFrame&) { return last_.seen; };
  }

 private:
  std::istream& in_;
  int line_ = 0;
  capture::DetectionLine last_;
};

/// "B,G,R" -> a colour.
cv::Scalar colour_of(const std::string& text, const std::string& option) {
  const std::vector<double> c = parse_numbers(text, 3, option);
  for (const double v : c) {
    if (!(v >= 0 && v <= 255)) throw InputError(option + " " + text + ": each of B,G,R must be 0..255");
  }
  return cv::Scalar(c[0], c[1], c[2]);
}

/// "PRESET[:SEED]" -> the scenario.
sim::Scenario scenario_of(const std::string& spec, const std::string& option) {
  const std::size_t colon = spec.find(':');
  std::uint64_t seed = 1;
  if (colon != std::string::npos) {
    const std::vector<double> s = parse_numbers(spec.substr(colon + 1), 1, option);
    if (!(s[0] >= 0 && s[0] == std::floor(s[0]))) throw InputError(option + " " + spec + ": the seed must be a whole number");
    seed = std::uint64_t(s[0]);
  }
  return sim::scenario_by_name(spec.substr(0, colon), seed);
}

struct Series {
  std::string name;
  cv::Scalar colour;
  std::vector<std::pair<double, double>> points;  ///< (s, px)
};

/// The pixel error over time, one line a controller.
void write_plot(const std::string& path, const std::vector<Series>& series, const std::string& title) {
  const int width = 960, height = 420, left = 70, right = 20, top = 40, bottom = 50;
  cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
  double t_max = 1e-9, e_max = 1e-9;
  for (const Series& s : series) {
    for (const auto& [t, e] : s.points) {
      t_max = std::max(t_max, t);
      e_max = std::max(e_max, std::min(e, 200.0));
    }
  }
  e_max = std::max(2.0, std::ceil(e_max / 2) * 2);
  const auto x_of = [&](double t) { return left + int(std::lround((width - left - right) * t / t_max)); };
  const auto y_of = [&](double e) { return height - bottom - int(std::lround((height - top - bottom) * std::min(e, e_max) / e_max)); };
  for (int k = 0; k <= 4; ++k) {
    const double e = e_max * k / 4;
    cv::line(image, {left, y_of(e)}, {width - right, y_of(e)}, cv::Scalar(225, 225, 225), 1);
    char label[32];
    std::snprintf(label, sizeof label, "%.1f", e);
    cv::putText(image, label, {8, y_of(e) + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  for (int k = 0; k <= 5; ++k) {
    const double t = t_max * k / 5;
    char label[32];
    std::snprintf(label, sizeof label, "%.1f s", t);
    cv::putText(image, label, {x_of(t) - 16, height - bottom + 20}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
  }
  cv::rectangle(image, {left, top}, {width - right, height - bottom}, cv::Scalar(120, 120, 120), 1);
  cv::putText(image, title, {left, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(image, "pixel error, px", {8, height - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  int legend = 0;
  for (const Series& s : series) {
    std::vector<cv::Point> line;
    for (const auto& [t, e] : s.points) line.emplace_back(x_of(t), y_of(e));
    if (line.size() > 1) cv::polylines(image, line, false, s.colour, 1, cv::LINE_AA);
    cv::line(image, {width - right - 220, top + 18 + 20 * legend}, {width - right - 190, top + 18 + 20 * legend}, s.colour, 2);
    cv::putText(image, s.name, {width - right - 182, top + 23 + 20 * legend}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    ++legend;
  }
  std::vector<uchar> png;
  cv::imencode(".png", image, png);
  io::write_file_atomically(path, std::string(png.begin(), png.end()));
}

/// --target aruco[:ID] -> the marker id (-1: any); empty for other targets.
std::optional<int> marker_of(const std::string& target) {
  if (target.rfind("aruco", 0) != 0) return std::nullopt;
  if (target == "aruco") return -1;
  if (target.size() < 7 || target[5] != ':') throw InputError("--target " + target + ": write aruco or aruco:ID");
  const std::vector<double> id = parse_numbers(target.substr(6), 1, "--target");
  if (!(id[0] >= 0 && id[0] < 1000 && id[0] == std::floor(id[0]))) throw InputError("--target " + target + ": the id is a whole number");
  return int(id[0]);
}

/// The option checks that need no file or hardware. Throws InputError.
void check_options(const TrackCommand& c) {
  if (c.calibration.empty()) throw InputError("--calib is needed: the calibration of the rig that tracks");
  if (c.sim.empty() == c.device.empty()) {
    throw InputError(c.sim.empty() ? "give --device PORT (a board; pt_fwsim's --link) or --sim PRESET (no hardware)"
                                   : "--sim runs on a simulated board: leave out --device");
  }
  if (!c.sim.empty() && !c.camera.empty()) throw InputError("--sim renders its own camera: leave out --camera");
  if (c.target != "blob" && c.target != "json" && c.target != "face" && c.target.rfind("aruco", 0) != 0) {
    throw InputError("--target must be blob, aruco[:ID], face or json, not '" + c.target + "'");
  }
  if (c.target == "face" && !c.sim.empty()) throw InputError("--target face needs a camera that sees faces: --sim renders a disc or a marker");
  if (!c.device.empty() && c.camera.empty() && c.target != "json") {
    throw InputError("--device needs --camera SOURCE (or --target json: the detections on stdin)");
  }
  if (!c.sim.empty() && c.target == "json") throw InputError("--sim's target is its own rendered disc: --target json needs --device");
  if (c.controller != "pantilt" && c.controller != "pid" && c.controller != "both") {
    throw InputError("--controller must be pantilt, pid or both, not '" + c.controller + "'");
  }
  if (c.controller == "both" && c.sim.empty()) throw InputError("--controller both runs the synthetic rig twice: it needs --sim");
  if (!(c.seconds > 0.0)) throw InputError("--seconds must be positive");
  if (!(c.slew_us_per_s > 0.0)) throw InputError("--slew must be positive (us/s)");
  if (!(c.command_latency_s >= 0.0) || !(c.camera_latency_s >= 0.0) || !(c.latency_sigma_s >= 0.0)) {
    throw InputError("the latencies and their sigma must be at least 0 s");
  }
  if (!(c.dead_zone_us >= 0.0)) throw InputError("--dead-zone must be at least 0 us");
  if (!(c.diameter_m > 0.0)) throw InputError("--diameter must be positive (m)");
  if (!(c.fps > 0.0)) throw InputError("--fps must be positive");
  if (!(c.exposure_s >= 0.0 && c.exposure_s < 1.0 / c.fps)) throw InputError("--exposure must be 0 or more and shorter than a frame");
  if (c.measure_latency && c.target == "json") throw InputError("--measure-latency needs a camera's images, not --target json");
}

}  // namespace

int run_track(const TrackCommand& command, std::istream& in, std::ostream& out, std::ostream& err) {
  try {
    check_options(command);
    const io::Calibration calibration = io::read_calibration(command.calibration);
    std::optional<Eigen::Vector2d> pixel;
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    const capture::PidGains gains = [&] {
      const std::vector<double> k = parse_numbers(command.pid, 3, "--pid");
      return capture::PidGains{k[0], k[1], k[2]};
    }();
    const capture::TargetMotion motion = capture::target_motion(command.motion);
    const cv::Scalar low = colour_of(command.blob_low, "--blob-low"), high = colour_of(command.blob_high, "--blob-high");
    const std::optional<int> marker = marker_of(command.target);

    std::vector<std::string> controllers = {command.controller};
    if (command.controller == "both") controllers = {"pantilt", "pid"};
    std::vector<Series> series;
    std::ostringstream log;
    const bool simulated = !command.sim.empty() || (command.target != "json" && command.camera.rfind("simtarget:", 0) == 0);
    log << "controller,now_s,exposed_s,seen,u_px,v_px,state,moved,pan_us,tilt_us" << (simulated ? ",true_error_px" : "") << "\n";
    bool interrupted = false;
    for (const std::string& name : controllers) {
      // The hardware, or the synthetic rig (a fresh one for each controller: the same target).
      std::optional<sim::Scenario> scenario;
      std::unique_ptr<device::ServoLink> link;
      std::unique_ptr<capture::TruePoseSource> poses;
      std::unique_ptr<capture::Camera> camera;
      capture::SimTargetCamera* sim_camera = nullptr;
      capture::Detector detect;
      capture::SimTargetOptions target_options;
      target_options.fps = command.fps;
      target_options.latency_s = command.camera_latency_s;
      target_options.diameter_m = command.diameter_m;
      target_options.exposure_s = command.exposure_s;
      // A marker target: the simulated cameras render that marker (any: 0) in place of the disc.
      if (marker) target_options.marker_id = std::max(*marker, 0);
      const PinholeCamera& calibrated = calibration.model.camera;
      const auto check_size = [&](const sim::Scenario& s, const std::string& option) {
        if (s.truth.camera.width != calibrated.width || s.truth.camera.height != calibrated.height) {
          throw InputError(command.calibration + ": the calibration's camera is " + std::to_string(calibrated.width) + " x " +
                           std::to_string(calibrated.height) + ", " + option + "'s images " + std::to_string(s.truth.camera.width) +
                           " x " + std::to_string(s.truth.camera.height) + ": is this the rig it calibrated?");
        }
      };
      if (!command.sim.empty()) {
        scenario = scenario_of(command.sim, "--sim");
        check_size(*scenario, "--sim " + command.sim);
        auto board = std::make_unique<capture::SimSlewingBoard>(*scenario, command.slew_us_per_s, command.command_latency_s);
        auto target = std::make_unique<capture::SimTargetCamera>(*scenario, *board, motion, target_options);
        sim_camera = target.get();
        link = std::move(board);
        camera = std::move(target);
      } else {
        device::SerialOptions serial;
        serial.banner_timeout_s = command.banner_timeout_s;
        if (command.target == "json") {
          auto lines = std::make_unique<JsonLinesCamera>(in);
          detect = lines->detector();
          camera = std::move(lines);
          link = device::open_serial_link(command.device, serial);
        } else if (command.camera.rfind("simtarget:", 0) == 0) {
          scenario = scenario_of(command.camera.substr(10), "--camera");
          check_size(*scenario, "--camera " + command.camera);
          link = device::open_serial_link(command.device, serial);
          poses = capture::widths_pose_source(*scenario, command.sim_widths.empty() ? command.device + ".widths" : command.sim_widths);
          target_options.latency_s = command.exposure_s / 2;  // rendered as exposed, from the widths then
          auto target = std::make_unique<capture::SimTargetCamera>(*scenario, *poses, motion, target_options);
          sim_camera = target.get();
          camera = std::move(target);
        } else {
          capture::CameraOptions options;
          options.width = calibrated.width;
          options.height = calibrated.height;
          camera = capture::open_camera(command.camera, options).camera;
          link = device::open_serial_link(command.device, serial);
        }
      }
      if (!detect && command.target == "face") {
        detect = capture::face_detector(command.cascade.empty() ? capture::kFaceCascade : command.cascade, command.face_width_m, calibrated);
      }
      if (!detect && marker) detect = capture::aruco_detector(command.dictionary, *marker, command.diameter_m, calibrated);
      if (!detect) detect = capture::blob_detector(low, high, command.diameter_m, calibrated);
      const PanTiltModel model = device::within_board_limits(calibration.model, link->limits());
      err << "pt_track: " << link->firmware() << (command.device.empty() ? "" : " on " + command.device) << ", camera "
          << camera->description() << ", " << name << std::endl;
      if (command.measure_latency) {
        const capture::LatencyMeasurement m = capture::measure_latency(*link, *camera);
        char line[320];
        std::snprintf(line, sizeof line,
                      "latency: the image moved in the frame %s %.1f ms after the command (frames %.1f ms apart: the "
                      "latency lies within one frame before that)%s\n",
                      m.stamped ? "exposed" : "that arrived", m.command_to_motion_s * 1e3, m.frame_period_s * 1e3,
                      m.stamped ? "; give it as --command-latency" : "; the frames are not stamped: this includes the camera's latency");
        out << line;
        return kExitOk;
      }

      // At rest, settled, then the loop.
      link->move(model.pan_servo.rest_us(), model.tilt_servo.rest_us());
      link->wait_until_settled(10.0);
      std::unique_ptr<capture::TrackController> controller;
      if (name == "pid") {
        controller = std::make_unique<capture::PixelPid>(model, gains, gains, pixel, model.pan_servo.rest_us(), model.tilt_servo.rest_us());
      } else {
        capture::TrackerOptions options;
        options.pixel = pixel;
        options.slew_us_per_s = command.slew_us_per_s;
        options.command_latency_s = command.command_latency_s;
        options.camera_latency_s = command.camera_latency_s;
        options.dead_zone_us = command.dead_zone_us;
        options.latency_sigma_s = command.latency_sigma_s;
        options.exposure_s = command.exposure_s;
        controller = std::make_unique<capture::Tracker>(model, options, model.pan_servo.rest_us(), model.tilt_servo.rest_us(),
                                                        link->now_s());
      }
      const Eigen::Vector2d aimed_at = controller->pixel_px();
      const double start_s = link->now_s();
      int frames = 0, seen = 0, moves = 0;
      double seen_sum = 0.0, next_report_s = 1.0;
      Series s{name == "pid" ? "per-axis PID" : "pantilt tracker", name == "pid" ? cv::Scalar(0, 130, 255) : cv::Scalar(200, 90, 0), {}};
      capture::TrackLoopOptions loop;
      loop.duration_s = command.seconds;
      loop.cancelled = [] { return track_interrupted.load(); };
      loop.on_sample = [&](const capture::TrackSample& sample) {
        ++frames;
        moves += sample.command.move ? 1 : 0;
        const double t = sample.now_s - start_s;
        double error_px = std::nan("");
        if (sample.seen) {
          ++seen;
          error_px = (sample.seen->pixel_px - aimed_at).norm();
          seen_sum += error_px * error_px;
        }
        double true_px = std::nan("");
        if (sim_camera && !sim_camera->truth().empty()) {
          const capture::TargetTruth& truth = sim_camera->truth().back();
          true_px = truth.pixel_px ? (*truth.pixel_px - aimed_at).norm() : std::nan("");
        }
        const double plotted = std::isfinite(true_px) ? true_px : error_px;
        if (std::isfinite(plotted)) s.points.emplace_back(t, plotted);
        char row[320];
        std::snprintf(row, sizeof row, "%s,%.4f,%.4f,%d,%.3f,%.3f,%s,%d,%.1f,%.1f", name.c_str(), sample.now_s, sample.exposed_s,
                      sample.seen ? 1 : 0, sample.seen ? sample.seen->pixel_px.x() : std::nan(""),
                      sample.seen ? sample.seen->pixel_px.y() : std::nan(""), sample.command.state.c_str(),
                      sample.command.move ? 1 : 0, sample.command.pan_us, sample.command.tilt_us);
        log << row;
        if (sim_camera) {
          std::snprintf(row, sizeof row, ",%.3f", true_px);
          log << row;
        }
        log << "\n";
        if (t >= next_report_s) {
          next_report_s += 1.0;
          std::snprintf(row, sizeof row, "pt_track: %s %.0f s: %s, %d frames, %d moves%s", name.c_str(), t,
                        sample.command.state.c_str(), frames, moves, std::isfinite(plotted) ? "" : " (not seen)");
          err << row;
          if (std::isfinite(plotted)) err << ", " << std::round(plotted * 100) / 100 << " px off";
          err << std::endl;
        }
      };
      try {
        capture::run_tracking(*link, *camera, detect, *controller, loop);
      } catch (const EndOfInput&) {
        err << "pt_track: the detections on stdin ended" << std::endl;
      }
      interrupted = interrupted || track_interrupted.load();
      const double elapsed_s = std::max(link->now_s() - start_s, 1e-9);
      char line[400];
      std::snprintf(line, sizeof line, "%s: %d frames in %.1f s, target seen in %d (%.0f %%), %.1f commands/s, %.2f px rms as seen",
                    name.c_str(), frames, elapsed_s, seen, 100.0 * seen / std::max(frames, 1), moves / elapsed_s,
                    seen ? std::sqrt(seen_sum / seen) : std::nan(""));
      out << line;
      if (sim_camera) {
        double sum = 0.0;
        int n = 0;
        for (const capture::TargetTruth& t : sim_camera->truth()) {
          if (t.exposed_s - start_s < 1.0) continue;  // after the first second
          sum += t.pixel_px ? (*t.pixel_px - aimed_at).squaredNorm() : 1e6;
          ++n;
        }
        std::snprintf(line, sizeof line, ", %.2f px rms true after the first second", n ? std::sqrt(sum / n) : std::nan(""));
        out << line;
      }
      out << "\n";
      link->move(model.pan_servo.rest_us(), model.tilt_servo.rest_us());  // back to rest
      series.push_back(std::move(s));
      if (interrupted) break;
    }
    if (!command.log.empty()) {
      io::write_file_atomically(command.log, log.str());
      out << "wrote " << command.log << "\n";
    }
    if (!command.plot.empty()) {
      write_plot(command.plot, series, "pt_track: " + command.motion + (command.sim.empty() ? "" : " on sim " + command.sim));
      out << "wrote " << command.plot << "\n";
    }
    return interrupted ? kExitInterrupted : kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_track: " << e.what() << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    err << "pt_track: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
