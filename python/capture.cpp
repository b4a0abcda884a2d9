// Cameras and boards of Python's own, and the live work that drives them: pantilt.Frame,
// pantilt.Camera and pantilt.Board (base classes a user's class derives from: pybind11
// trampolines onto capture::Camera and device::ServoLink), sim_camera() (the synthetic rig at a
// board's pulses), calibrate_live() (pt_calibrate --device), check_aim() (pt_check), view()
// (pt_view) and track() (pt_track) with its simulated board and target camera. The live
// calls keep the GIL: every step calls back into the user's Python.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <thread>

#include "bindings.hpp"
#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/capture/session.hpp"
#include "pantilt/capture/sim_camera.hpp"
#include "pantilt/capture/sim_tracking.hpp"
#include "pantilt/capture/targets.hpp"
#include "pantilt/capture/tracking.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/eval/check.hpp"
#include "pantilt/view/view.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {
namespace {

/// What a Python camera's grab() returns: the colour image (H x W x 3, uint8, BGR as OpenCV's),
/// the depth in metres registered to it (H x W, float; 0 or NaN: no reading) or None, and when it
/// was exposed on the board's clock.
struct Frame {
  py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> color;
  std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> depth_m;
  double time_s = std::nan("");
};

/// A built-in detector for Python (blob_detector()): held in a class of its own, so that
/// pybind11 does not turn the std::function into a Python function of a library frame.
struct BuiltinDetector {
  capture::Detector detect;
};

/// A library frame for Python: the colour image copied, depth in metres (steps of depth_scale_m).
Frame frame_of(const capture::CapturedFrame& f, double depth_scale_m) {
  py::array_t<std::uint8_t> color({f.color.rows, f.color.cols, 3});
  std::memcpy(color.mutable_data(), f.color.data, std::size_t(f.color.total() * f.color.elemSize()));
  Frame frame{color, std::nullopt, f.time_s};
  if (!f.depth.empty()) {
    py::array_t<double> depth({f.depth.rows, f.depth.cols});
    double* out = depth.mutable_data();
    for (int r = 0; r < f.depth.rows; ++r) {
      for (int k = 0; k < f.depth.cols; ++k) *out++ = f.depth.at<std::uint16_t>(r, k) * depth_scale_m;
    }
    frame.depth_m = depth;
  }
  return frame;
}

/// A Python Frame as the library's: the colour copied, depth in steps of depth_scale_m (0: none);
/// `who` names the camera in errors.
capture::CapturedFrame captured_of(const Frame& frame, double depth_scale_m, const std::string& who) {
  const py::buffer_info c = frame.color.request();
  if (c.ndim != 3 || c.shape[2] != 3) {
    throw InputError(who + ": Frame.color must be H x W x 3 (BGR, uint8), not of " + std::to_string(c.ndim) +
                     " dimensions");
  }
  capture::CapturedFrame out;
  out.time_s = frame.time_s;
  const int rows = int(c.shape[0]);
  const int cols = int(c.shape[1]);
  out.color = cv::Mat(rows, cols, CV_8UC3, c.ptr).clone();
  if (frame.depth_m) {
    const py::buffer_info d = frame.depth_m->request();
    if (d.ndim != 2 || d.shape[0] != rows || d.shape[1] != cols) {
      throw InputError(who + ": Frame.depth_m must be H x W, the colour image's size");
    }
    out.depth = cv::Mat(rows, cols, CV_16UC1);
    const double* metres = static_cast<const double*>(d.ptr);
    for (int r = 0; r < rows; ++r) {
      for (int k = 0; k < cols; ++k) {
        const double z = metres[std::size_t(r) * std::size_t(cols) + std::size_t(k)] / depth_scale_m;
        out.depth.at<std::uint16_t>(r, k) = std::isfinite(z) && z > 0.5 && z < 65535.5 ? std::uint16_t(std::lround(z)) : 0;
      }
    }
  }
  return out;
}

/// pantilt.Camera: a user's camera. grab() (required) returns a Frame; has_depth() and
/// description() may be overridden; depth is stored in steps of depth_scale_m, as rig.yaml's.
class PythonCamera : public capture::Camera {
 public:
  explicit PythonCamera(double depth_scale_m) : depth_scale_m_(depth_scale_m) {
    if (!(depth_scale_m > 0.0)) throw InputError("Camera(depth_scale_m=" + std::to_string(depth_scale_m) + "): must be positive");
  }
  capture::CapturedFrame grab() override {
    py::gil_scoped_acquire gil;
    const py::function grab = py::get_override(static_cast<const capture::Camera*>(this), "grab");
    if (!grab) throw InputError(description() + ": a pantilt.Camera must define grab(), returning a pantilt.Frame");
    const py::object returned = grab();
    if (!py::isinstance<Frame>(returned)) {
      throw InputError(description() + ".grab() returned " + std::string(py::str(py::type::of(returned).attr("__name__"))) +
                       ", not a pantilt.Frame");
    }
    return captured_of(returned.cast<const Frame&>(), depth_scale_m_, description());
  }
  bool has_depth() const override {
    py::gil_scoped_acquire gil;
    if (const py::function f = py::get_override(static_cast<const capture::Camera*>(this), "has_depth")) return f().cast<bool>();
    return false;
  }
  std::string description() const override {
    py::gil_scoped_acquire gil;
    if (const py::function f = py::get_override(static_cast<const capture::Camera*>(this), "description")) {
      return f().cast<std::string>();
    }
    const py::object self = py::cast(static_cast<const capture::Camera*>(this));
    return "Python camera " + std::string(py::str(py::type::of(self).attr("__name__")));
  }
  void passed_through(double pan_us, double tilt_us) override {
    py::gil_scoped_acquire gil;
    if (const py::function f = py::get_override(static_cast<const capture::Camera*>(this), "passed_through")) f(pan_us, tilt_us);
  }
  double depth_scale_m() const { return depth_scale_m_; }

 private:
  double depth_scale_m_;
};

/// pantilt.Board: a user's servo board. move(pan_us, tilt_us) starts a move and returns at
/// once, wait_settled(timeout_s) returns when both servos are there, limits_us() gives
/// (pan_min, pan_max, tilt_min, tilt_max), now_s() its clock; wait_s(seconds) waits on that
/// clock (default: sleeps, for a real board; a simulated one advances its time). The rest of
/// the board interface (status, the pulses' step, the limits' check) is the library's.
class PythonBoard : public device::ServoLink {
 public:
  void move(double pan_us, double tilt_us) override {
    const device::ServoLimits l = limits();
    if (pan_us < l.pan_min_us || pan_us > l.pan_max_us || tilt_us < l.tilt_min_us || tilt_us > l.tilt_max_us) {
      char text[200];
      std::snprintf(text, sizeof text, "%s: pan %.1f us, tilt %.1f us is outside its limits (pan %.1f..%.1f, tilt %.1f..%.1f us)",
                    firmware().c_str(), pan_us, tilt_us, l.pan_min_us, l.pan_max_us, l.tilt_min_us, l.tilt_max_us);
      throw device::DeviceError(text);
    }
    target_pan_us_ = quantise_pulse_us(pan_us);
    target_tilt_us_ = quantise_pulse_us(tilt_us);
    settled_ = false;
    call("move", target_pan_us_, target_tilt_us_);
  }
  device::ServoStatus status() override {
    if (std::isnan(target_pan_us_)) {
      // Before the first move: the middle of the limits (a hobby servo's centre).
      const device::ServoLimits l = limits();
      target_pan_us_ = quantise_pulse_us((l.pan_min_us + l.pan_max_us) / 2);
      target_tilt_us_ = quantise_pulse_us((l.tilt_min_us + l.tilt_max_us) / 2);
      settled_ = true;
    }
    device::ServoStatus s;
    s.pan_us = s.target_pan_us = target_pan_us_;
    s.tilt_us = s.target_tilt_us = target_tilt_us_;
    s.settled = settled_;
    s.attached = true;
    return s;
  }
  device::ServoLimits limits() override {
    const py::object got = call("limits_us");
    const auto l = got.cast<std::tuple<double, double, double, double>>();
    return {std::get<0>(l), std::get<1>(l), std::get<2>(l), std::get<3>(l)};
  }
  device::ServoStatus wait_until_settled(double timeout_s) override {
    call("wait_settled", timeout_s);
    status();
    settled_ = true;
    return status();
  }
  std::string firmware() const override {
    py::gil_scoped_acquire gil;
    if (const py::function f = py::get_override(static_cast<const device::ServoLink*>(this), "firmware")) {
      return f().cast<std::string>();
    }
    const py::object self = py::cast(static_cast<const device::ServoLink*>(this));
    return "Python board " + std::string(py::str(py::type::of(self).attr("__name__")));
  }
  double now_s() override { return call("now_s").cast<double>(); }
  void wait_s(double seconds) override {
    {
      py::gil_scoped_acquire gil;
      if (const py::function f = py::get_override(static_cast<const device::ServoLink*>(this), "wait_s")) {
        f(seconds);
        return;
      }
    }
    py::gil_scoped_release released;
    if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }

 private:
  template <typename... Args>
  py::object call(const char* name, Args... args) const {
    py::gil_scoped_acquire gil;
    const py::function f = py::get_override(static_cast<const device::ServoLink*>(this), name);
    if (!f) throw InputError(firmware() + ": a pantilt.Board must define " + name + "()");
    return f(args...);
  }
  double target_pan_us_ = std::nan("");
  double target_tilt_us_ = std::nan("");
  bool settled_ = true;
};

/// The board behind a Python object: pantilt.ServoLink (the serial link) or a pantilt.Board.
device::ServoLink& board_of(const py::object& board) {
  if (py::isinstance<SerialLinkHolder>(board)) return board.cast<SerialLinkHolder&>().get();
  if (py::isinstance<device::ServoLink>(board)) return board.cast<device::ServoLink&>();  // a Board, SimSlewingBoard
  throw InputError(std::string("board: a pantilt.ServoLink (open_serial_link) or a pantilt.Board, not ") +
                   std::string(py::str(py::type::of(board).attr("__name__"))));
}

/// Ctrl-C in a live loop: Python's KeyboardInterrupt, raised at the next move.
bool interrupted() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  return false;
}

std::function<void(const std::string&)> log_of(const py::object& log) {
  if (log.is_none()) return {};
  return [log](const std::string& line) {
    py::gil_scoped_acquire gil;
    log(line);
  };
}

/// The tracker's options from Python's keyword arguments (Tracker and run_tracking share them).
capture::TrackerOptions tracker_options(const std::optional<Eigen::Vector2d>& pixel, double slew_us_per_s,
                                        double command_latency_s, double camera_latency_s, double latency_sigma_s,
                                        double dead_zone_us, double exposure_s) {
  capture::TrackerOptions options;
  options.exposure_s = exposure_s;
  options.pixel = pixel;
  options.slew_us_per_s = slew_us_per_s;
  options.command_latency_s = command_latency_s;
  options.camera_latency_s = camera_latency_s;
  options.latency_sigma_s = latency_sigma_s;
  options.dead_zone_us = dead_zone_us;
  return options;
}

}  // namespace

void bind_capture(py::module_& m) {
  py::class_<Frame>(m, "Frame",
                    "What a pantilt.Camera's grab() returns: color (H x W x 3 uint8, BGR as OpenCV's), depth_m\n"
                    "(H x W metres registered to colour; 0 or NaN: no reading) or None, and time_s, when it was\n"
                    "exposed on the board's clock (Board.now_s()); NaN when unknown.")
      .def(py::init([](py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast> color,
                       std::optional<py::array_t<double, py::array::c_style | py::array::forcecast>> depth_m, double time_s) {
             return Frame{std::move(color), std::move(depth_m), time_s};
           }),
           "color"_a, "depth_m"_a = py::none(), "time_s"_a = std::nan(""))
      .def_readwrite("color", &Frame::color)
      .def_readwrite("depth_m", &Frame::depth_m)
      .def_readwrite("time_s", &Frame::time_s);

  py::class_<capture::Camera, PythonCamera>(
      m, "Camera",
      "A camera of your own (RealSense, a Pi camera, anything): derive from it and define grab(),\n"
      "returning a pantilt.Frame taken now (drop stale buffered frames first); has_depth() (default\n"
      "False), description() and passed_through(pan_us, tilt_us) may be defined too. Every live call takes one: calibrate_live,\n"
      "check_aim. Depth is kept in steps of depth_scale_m (rig.yaml's). sim_camera() makes one of the\n"
      "synthetic rig.")
      .def(py::init<double>(), "depth_scale_m"_a = 0.001)
      .def(
          "grab",
          [](capture::Camera& c, double depth_scale_m) { return frame_of(c.grab(), depth_scale_m); },
          "depth_scale_m"_a = 0.001,
          "A frame taken now, as a pantilt.Frame; depth_scale_m: the steps the camera's depth comes in\n"
          "(rig.yaml's; a sim camera's is its scenario's sensor.depth_scale_m).")
      .def("has_depth", &capture::Camera::has_depth)
      .def("description", &capture::Camera::description)
      .def("passed_through", &capture::Camera::passed_through, "pan_us"_a, "tilt_us"_a,
           "Called when the board settled at these pulses without a frame (a take-up pose below an\n"
           "aim): a synthetic camera's servos go there too; a real camera need not define it.");

  py::class_<device::ServoLink, PythonBoard>(
      m, "Board",
      "A servo board of your own (a PCA9685 HAT, an ESP32, Dynamixels): derive from it and define\n"
      "move(pan_us, tilt_us) (start a move, return at once), wait_settled(timeout_s) (return when\n"
      "both servos are there; raise on timeout), limits_us() -> (pan_min, pan_max, tilt_min, tilt_max)\n"
      "and now_s() (its clock, the one frames' time_s are on); wait_s(seconds) waits on that clock\n"
      "(default: sleeps; a simulated board advances its time instead, so loops run faster than real\n"
      "time). Pulses reach move() on the firmware's 0.5 us step and inside limits_us(); before the\n"
      "first move the servos are taken to be at the middle of the limits.")
      .def(py::init<>())
      .def("status", &device::ServoLink::status, "The last commanded pulses (ServoStatus).")
      .def("move_to",
           [](device::ServoLink& link, const PanTiltModel& model, double pan_us, double tilt_us, double settle_timeout_s) {
             return device::move_approaching(link, device::within_board_limits(model, link.limits()), pan_us, tilt_us,
                                             settle_timeout_s);
           },
           "model"_a, "pan_us"_a, "tilt_us"_a, "settle_timeout_s"_a = 5.0,
           "Moves to aim()'s pulses arriving from below, as ServoLink.move_to does.");

  m.def(
      "sim_camera",
      [](const sim::Scenario& scenario, const py::object& board) {
        device::ServoLink* link = &board_of(board);
        return std::unique_ptr<capture::Camera>(capture::make_sim_camera(
            scenario,
            [link] {
              const device::ServoStatus s = link->status();
              return std::pair{s.target_pan_us, s.target_tilt_us};
            },
            "pulses from " + link->firmware()));
      },
      "scenario"_a, "board"_a, py::keep_alive<0, 2>(),
      "The synthetic rig as a camera: each grab renders the scenario with its true servos at the\n"
      "board's last commanded pulses (the camera pt_calibrate's sim: source is, without pt_fwsim).");

  const capture::SessionOptions session;
  m.def(
      "calibrate_live",
      [](capture::Camera& camera, const py::object& board, const io::DatasetRig& rig, const std::filesystem::path& dataset,
         int pan_frames, int tilt_frames, int mixed_frames, int stations, int placements, double settle_s,
         const std::string& existing, const py::object& place_board, const py::object& log, const py::kwargs& calibrate) {
        capture::SessionOptions options;
        options.pan_frames = pan_frames;
        options.tilt_frames = tilt_frames;
        options.mixed.frames = mixed_frames;
        options.stations = stations;
        options.placements = placements;
        options.settle_s = settle_s;
        options.existing = existing == "refuse"      ? capture::ExistingDataset::refuse
                           : existing == "overwrite" ? capture::ExistingDataset::overwrite
                           : existing == "resume"    ? capture::ExistingDataset::resume
                                                     : throw InputError("existing='" + existing +
                                                                        "': 'refuse', 'overwrite' or 'resume'");
        if (!place_board.is_none()) {
          options.place_board = [place_board](int station, const std::string& instruction) {
            py::gil_scoped_acquire gil;
            place_board(station, instruction);
          };
        }
        options.log = log_of(log);
        options.cancelled = interrupted;
        capture::run_session(board_of(board), camera, rig, dataset, options);
        return py::module_::import("pantilt").attr("calibrate_dataset")(dataset, **calibrate);
      },
      "camera"_a, "board"_a, "rig"_a, "save_dataset"_a, "pan_frames"_a = session.pan_frames,
      "tilt_frames"_a = session.tilt_frames, "mixed_frames"_a = session.mixed.frames, "stations"_a = session.stations,
      "placements"_a = session.placements, "settle_s"_a = session.settle_s, "existing"_a = "refuse",
      "place_board"_a = py::none(), "log"_a = py::none(),
      "A live calibration session, as pt_calibrate --device --camera runs it: the rig sweeps itself\n"
      "through the board (a pantilt.Board or ServoLink), a frame from the camera (a pantilt.Camera) at\n"
      "each pose, the dataset written to save_dataset as it goes; then that dataset is calibrated by\n"
      "calibrate_dataset(save_dataset, **kwargs) (method=, intrinsics=, ... as its own). existing:\n"
      "'refuse', 'overwrite' or 'resume' (pt_calibrate's --overwrite, --resume). place_board(station,\n"
      "instruction) is called before each further station; log(line) gets the session's lines.\n"
      "Waits are on the board's clock. Ctrl-C raises KeyboardInterrupt at the next move (the dataset\n"
      "keeps the frames so far). Returns calibrate_dataset's DatasetCalibration.");

  py::class_<capture::Look>(m, "Look", "One frame of a closed-loop aim: the pulses, and where the target was found.")
      .def_readonly("pan_us", &capture::Look::pan_us)
      .def_readonly("tilt_us", &capture::Look::tilt_us)
      .def_readonly("error_px", &capture::Look::error_px, "Found minus the chosen pixel; None when not found.");
  py::class_<capture::ClosedLoopAim>(m, "ClosedLoopAim", "aim_closed_loop()'s outcome.")
      .def_readonly("open_loop", &capture::ClosedLoopAim::open_loop, "The model's aim (an AimResult).")
      .def_readonly("looks", &capture::ClosedLoopAim::looks)
      .def_readonly("within_tolerance", &capture::ClosedLoopAim::within_tolerance)
      .def_readonly("stopped", &capture::ClosedLoopAim::stopped, "Why the loop stopped.")
      .def_readonly("elapsed_s", &capture::ClosedLoopAim::elapsed_s, "The board's time from the first move, s.");
  const capture::ClosedLoopOptions loop;
  m.def(
      "aim_closed_loop",
      [](capture::Camera& camera, const py::object& board, const PanTiltModel& model, const Eigen::Vector3d& target_world_m,
         const py::function& find, const std::optional<Eigen::Vector2d>& pixel, double tolerance_px, int looks,
         double settle_s, double depth_scale_m) {
        device::ServoLink& link = board_of(board);
        AimOptions aim_options;
        aim_options.pixel = pixel;
        const capture::ClosedLoopOptions options{tolerance_px, looks, settle_s};
        const capture::TargetFinder finder = [&](const capture::CapturedFrame& frame, double pan_us, double tilt_us) {
          const py::object found = find(frame_of(frame, depth_scale_m), pan_us, tilt_us);
          return found.is_none() ? std::optional<Eigen::Vector2d>() : std::optional<Eigen::Vector2d>(found.cast<Eigen::Vector2d>());
        };
        return capture::aim_closed_loop(link, camera, device::within_board_limits(model, link.limits()), target_world_m,
                                        finder, aim_options, options);
      },
      "camera"_a, "board"_a, "model"_a, "target_world_m"_a, "find"_a, "pixel"_a = py::none(),
      "tolerance_px"_a = loop.tolerance_px, "looks"_a = loop.max_looks, "settle_s"_a = loop.settle_s,
      "depth_scale_m"_a = 0.001,
      "Aims at a world target and corrects by looking (docs/aiming.md): find(frame, pan_us, tilt_us)\n"
      "returns the target's pixel in a pantilt.Frame (a marker's centre, a corner) or None; the loop\n"
      "stops within tolerance_px of pixel (default: the principal point) or after `looks` frames.\n"
      "Each servo arrives from below; one whose share of the miss is within half the tolerance is\n"
      "held. Returns a ClosedLoopAim.");

  py::class_<eval::UnseenTarget>(m, "UnseenTarget", "A target aimed but not measured, and why.")
      .def_readonly("target", &eval::UnseenTarget::target)
      .def_readonly("reason", &eval::UnseenTarget::reason);
  py::class_<eval::TargetOutcome>(m, "TargetOutcome", "One target of the check: where its corner landed.")
      .def_readonly("target", &eval::TargetOutcome::target, "The corner's index, row * cols + col.")
      .def_property_readonly("status", [](const eval::TargetOutcome& o) { return std::string(to_string(o.status)); })
      .def_readonly("pan_us", &eval::TargetOutcome::pan_us)
      .def_readonly("tilt_us", &eval::TargetOutcome::tilt_us)
      .def_readonly("pixel_error_px", &eval::TargetOutcome::pixel_error_px, "Where the corner was found minus the pixel aimed at.")
      .def_readonly("error_m", &eval::TargetOutcome::error_m, "Its 3D position minus the point the aim predicted (camera frame).");
  py::class_<eval::Metrics>(m, "TargetingMetrics", "The paper's figures of merit over the targets measured.")
      .def_readonly("targets", &eval::Metrics::targets)
      .def_readonly("failed", &eval::Metrics::failed)
      .def_readonly("rmse_px", &eval::Metrics::rmse_px)
      .def_readonly("mae_x_px", &eval::Metrics::mae_x_px)
      .def_readonly("mae_y_px", &eval::Metrics::mae_y_px)
      .def_readonly("rmse_mm", &eval::Metrics::rmse_mm)
      .def_readonly("mae_x_mm", &eval::Metrics::mae_x_mm)
      .def_readonly("mae_y_mm", &eval::Metrics::mae_y_mm)
      .def_readonly("mae_z_mm", &eval::Metrics::mae_z_mm);
  py::class_<eval::CheckResult>(m, "CheckResult", "check_aim()'s outcome: each target, and the figures over them.")
      .def_readonly("outcomes", &eval::CheckResult::outcomes)
      .def_readonly("unseen", &eval::CheckResult::unseen)
      .def_readonly("warnings", &eval::CheckResult::warnings,
                    "What the landings say is wrong beyond their errors (a servo not moving, another rig's\n"
                    "calibration); empty on a working rig.")
      .def_readonly("metrics", &eval::CheckResult::metrics)
      .def_readonly("has_depth", &eval::CheckResult::has_depth)
      .def_readonly("pixel_px", &eval::CheckResult::pixel_px)
      .def_readonly("looks", &eval::CheckResult::looks, "Per measured target: the frames taken.")
      .def_readonly("looks_s", &eval::CheckResult::looks_s, "Per measured target: the board's time, s.")
      .def("__str__", [](const eval::CheckResult& r) { return eval::format_markdown(r.experiment("the live rig")); },
           "pt_check's table.")
      .def("csv", &eval::format_check_csv, "pt_check's check.csv: every target's pulses and errors.");

  const eval::CheckOptions check;
  m.def(
      "check_aim",
      [](capture::Camera& camera, const py::object& board, const PanTiltModel& model, const io::DatasetRig& rig,
         const std::optional<Eigen::Vector2d>& pixel, double settle_s, int rest_looks, int max_targets, bool correct,
         double tolerance_px, int looks, const py::object& log) {
        eval::CheckOptions options;
        if (correct) options.closed_loop = capture::ClosedLoopOptions{tolerance_px, looks};
        options.pixel = pixel;
        options.settle_s = settle_s;
        options.rest_looks = rest_looks;
        options.max_targets = max_targets;
        options.log = log_of(log);
        options.cancelled = interrupted;
        return eval::check_aim(board_of(board), camera, model, rig, options);
      },
      "camera"_a, "board"_a, "model"_a, "rig"_a, "pixel"_a = py::none(), "settle_s"_a = check.settle_s,
      "rest_looks"_a = check.rest_looks, "max_targets"_a = check.max_targets, "correct"_a = false,
      "tolerance_px"_a = capture::ClosedLoopOptions{}.tolerance_px, "looks"_a = capture::ClosedLoopOptions{}.max_looks,
      "log"_a = py::none(),
      "How well the calibrated model aims, measured by the camera (pt_check; docs/aiming.md): the\n"
      "board's corners measured at rest (the mean of rest_looks arrivals), each aimed in turn at\n"
      "pixel (default: the principal point) through the board, found again, its landing measured in\n"
      "px and mm as pt_eval measures it. rig: the board and depth scale (rig.yaml). correct=True:\n"
      "closed loop (pt_check --correct): each aim looked at again and corrected until the corner is\n"
      "within tolerance_px or `looks` frames were taken. Returns a CheckResult (str() is pt_check's\n"
      "table; looks and looks_s per measured target).");

  // --- tracking (pt_track; docs/tracking.md) ---
  py::class_<capture::Detection>(m, "Detection",
                                 "A target found in a frame: its pixel, and its depth (along the optical axis) or range\n"
                                 "(along the ray) when known, m.")
      .def(py::init([](const Eigen::Vector2d& pixel_px, std::optional<double> depth_m, std::optional<double> range_m) {
             return capture::Detection{pixel_px, depth_m, range_m};
           }),
           "pixel_px"_a, "depth_m"_a = py::none(), "range_m"_a = py::none())
      .def_readwrite("pixel_px", &capture::Detection::pixel_px)
      .def_readwrite("depth_m", &capture::Detection::depth_m)
      .def_readwrite("range_m", &capture::Detection::range_m);
  py::class_<BuiltinDetector>(m, "Detector", "A built-in detector (blob_detector()); track() takes it or a callable.")
      .def(
          "__call__",
          [](const BuiltinDetector& d, const Frame& frame, double depth_scale_m) {
            return d.detect(captured_of(frame, depth_scale_m, "the frame given to a Detector"));
          },
          "frame"_a, "depth_scale_m"_a = 0.001);
  m.def(
      "blob_detector",
      [](const PinholeCamera& camera, const std::tuple<double, double, double>& low_bgr,
         const std::tuple<double, double, double>& high_bgr, double diameter_m) {
        return BuiltinDetector{capture::blob_detector(cv::Scalar(std::get<0>(low_bgr), std::get<1>(low_bgr), std::get<2>(low_bgr)),
                                                      cv::Scalar(std::get<0>(high_bgr), std::get<1>(high_bgr), std::get<2>(high_bgr)),
                                                      diameter_m, camera)};
      },
      "camera"_a, "low_bgr"_a = std::tuple{0.0, 0.0, 150.0}, "high_bgr"_a = std::tuple{90.0, 90.0, 255.0}, "diameter_m"_a = 0.1,
      "The largest blob within [low_bgr, high_bgr] per channel, its range from its diameter (pt_track --target blob).");
  m.def(
      "aruco_detector",
      [](const PinholeCamera& camera, const std::string& dictionary, int id, double side_m) {
        return BuiltinDetector{capture::aruco_detector(dictionary, id, side_m, camera)};
      },
      "camera"_a, "dictionary"_a = "4X4_50", "id"_a = -1, "side_m"_a = 0.1,
      "An ArUco marker (OpenCV's aruco module; id -1: the first found): its centre, its range from its\n"
      "pose (pt_track --target aruco). As aim_closed_loop's find: lambda frame, pan, tilt: d(frame).pixel_px.");
  m.def(
      "face_detector",
      [](const PinholeCamera& camera, const std::string& cascade_file, double face_width_m) {
        return BuiltinDetector{capture::face_detector(cascade_file, face_width_m, camera)};
      },
      "camera"_a, "cascade_file"_a = capture::kFaceCascade, "face_width_m"_a = 0.15,
      "The largest face (OpenCV's Haar cascade; Debian's opencv-data): its box's centre, its range from\n"
      "the box's width taken as face_width_m (pt_track --target face).");
  py::class_<capture::TrackCommand>(m, "TrackCommand", "What a controller asked of the board after a frame.")
      .def_readonly("move", &capture::TrackCommand::move)
      .def_readonly("pan_us", &capture::TrackCommand::pan_us)
      .def_readonly("tilt_us", &capture::TrackCommand::tilt_us)
      .def_readonly("state", &capture::TrackCommand::state,
                    "tracking, still, coasting, lost, waiting, restarted or out of reach.")
      .def("__eq__", [](const capture::TrackCommand& a, const py::object& other) {
        if (!py::isinstance<capture::TrackCommand>(other)) return false;
        const auto& b = other.cast<const capture::TrackCommand&>();
        return a.move == b.move && a.pan_us == b.pan_us && a.tilt_us == b.tilt_us && a.state == b.state;
      });
  py::class_<capture::TrackSample>(m, "TrackSample", "One frame of a tracking run.")
      .def_readonly("exposed_s", &capture::TrackSample::exposed_s)
      .def_readonly("now_s", &capture::TrackSample::now_s)
      .def_readonly("seen", &capture::TrackSample::seen)
      .def_readonly("command", &capture::TrackSample::command);
  py::class_<capture::LatencyMeasurement>(m, "LatencyMeasurement", "measure_latency()'s outcome.")
      .def_readonly("command_to_motion_s", &capture::LatencyMeasurement::command_to_motion_s)
      .def_readonly("frame_period_s", &capture::LatencyMeasurement::frame_period_s)
      .def_readonly("stamped", &capture::LatencyMeasurement::stamped)
      .def_readonly("frames", &capture::LatencyMeasurement::frames);
  m.def(
      "measure_latency",
      [](capture::Camera& camera, const py::object& board, double step_us, double timeout_s) {
        return capture::measure_latency(board_of(board), camera, step_us, timeout_s);
      },
      "camera"_a, "board"_a, "step_us"_a = 40.0, "timeout_s"_a = 2.0,
      "From a command to the image moving (pt_track --measure-latency): the command latency to give\n"
      "track(); the scene must be still.");
  py::class_<capture::SimSlewingBoard, device::ServoLink>(
      m, "SimSlewingBoard",
      "The synthetic rig's board for tracking: servos slewing at slew_us_per_s, starting\n"
      "command_latency_s after a command, settling as the scenario's true servos do; its own clock.")
      .def(py::init<const sim::Scenario&, double, double>(), "scenario"_a, "slew_us_per_s"_a = 4400.0,
           "command_latency_s"_a = 0.02)
      .def("move", &capture::SimSlewingBoard::move, "pan_us"_a, "tilt_us"_a)
      .def("wait_settled", &capture::SimSlewingBoard::wait_until_settled, "timeout_s"_a)
      .def("limits_us",
           [](capture::SimSlewingBoard& b) {
             const device::ServoLimits l = b.limits();
             return std::tuple{l.pan_min_us, l.pan_max_us, l.tilt_min_us, l.tilt_max_us};
           })
      .def("wait_s", &capture::SimSlewingBoard::wait_s, "seconds"_a)
      .def("now_s", [](capture::SimSlewingBoard& b) { return b.now_s(); })
      .def("true_angles_at", &capture::SimSlewingBoard::true_angles_at, "t_s"_a)
      .def_property_readonly("moves", &capture::SimSlewingBoard::moves);
  py::class_<capture::SimTargetCamera, capture::Camera>(
      m, "SimTargetCamera",
      "The synthetic rig's camera for tracking: a red disc of diameter_m (marker_id >= 0: that ArUco\n"
      "marker of 4X4_50, diameter_m a side) moving as `motion` says\n"
      "(still, step[:DEG], constant[:DEG_PER_S], stops, sinusoid[:DEG], random[:DEG]), rendered at\n"
      "the board's true pose when each frame is exposed (fps), delivered latency_s later.")
      .def(py::init([](const sim::Scenario& scenario, capture::SimSlewingBoard& board, const std::string& motion, double fps,
                       double latency_s, double diameter_m, double detection_sigma_px, int marker_id, double exposure_s) {
             capture::SimTargetOptions options;
             options.exposure_s = exposure_s;
             options.fps = fps;
             options.latency_s = latency_s;
             options.diameter_m = diameter_m;
             options.detection_sigma_px = detection_sigma_px;
             options.marker_id = marker_id;
             return std::make_unique<capture::SimTargetCamera>(scenario, board, capture::target_motion(motion), options);
           }),
           "scenario"_a, "board"_a, "motion"_a = "random", "fps"_a = 30.0, "latency_s"_a = 0.05, "diameter_m"_a = 0.1,
           "detection_sigma_px"_a = 0.2, "marker_id"_a = -1, "exposure_s"_a = 0.0, py::keep_alive<1, 3>())
      .def(
          "detector", [](const capture::SimTargetCamera& c, const PinholeCamera& camera) { return BuiltinDetector{c.detector(camera)}; },
          "camera"_a, "Its disc's blob_detector with the calibrated camera.")
      .def(
          "true_pixels",
          [](const capture::SimTargetCamera& c) {
            std::vector<std::optional<Eigen::Vector2d>> out;
            for (const capture::TargetTruth& t : c.truth()) out.push_back(t.pixel_px);
            return out;
          },
          "Where the target really was in each frame grabbed (None: out of view).");

  const capture::TrackerOptions tracking;
  py::class_<capture::Tracker>(
      m, "Tracker",
      "pantilt's tracker on its own (run_tracking() drives it): step(seen, exposed_s, now_s) takes one\n"
      "frame's Detection (or None), when it was exposed and now (board clock), and returns the\n"
      "TrackCommand to send; the servos start at (pan_us, tilt_us), settled (docs/tracking.md).")
      .def(py::init([](const PanTiltModel& model, double pan_us, double tilt_us, double now_s,
                       const std::optional<Eigen::Vector2d>& pixel, double slew_us_per_s, double command_latency_s,
                       double camera_latency_s, double latency_sigma_s, double dead_zone_us, double detection_sigma_px,
                       double exposure_s) {
             capture::TrackerOptions options = tracker_options(pixel, slew_us_per_s, command_latency_s, camera_latency_s,
                                                               latency_sigma_s, dead_zone_us, exposure_s);
             options.detection_sigma_px = detection_sigma_px;
             return capture::Tracker(model, options, pan_us, tilt_us, now_s);
           }),
           "model"_a, "pan_us"_a, "tilt_us"_a, "now_s"_a = 0.0, "pixel"_a = py::none(),
           "slew_us_per_s"_a = tracking.slew_us_per_s, "command_latency_s"_a = tracking.command_latency_s,
           "camera_latency_s"_a = tracking.camera_latency_s, "latency_sigma_s"_a = tracking.latency_sigma_s,
           "dead_zone_us"_a = tracking.dead_zone_us, "detection_sigma_px"_a = tracking.detection_sigma_px,
           "exposure_s"_a = tracking.exposure_s)
      .def("step", &capture::Tracker::step, "seen"_a, "exposed_s"_a, "now_s"_a)
      .def("pose_at", &capture::Tracker::pose_at, "t_s"_a, "The pose it believes the rig had at t_s.")
      .def(
          "world_point", [](const capture::Tracker& t, const capture::Detection& seen, double t_s) { return t.world_point(seen, t_s).first; },
          "seen"_a, "t_s"_a, "The world point (m) a detection in a frame exposed at t_s is.")
      .def("target_at", [](const capture::Tracker& t, double t_s) { return t.filter().position_at(t_s); }, "t_s"_a,
           "The filter's predicted target position (world, m).");

  m.def(
      "run_tracking",
      [](capture::Camera& camera, const py::object& board, const PanTiltModel& calibrated, const py::object& detect,
         const std::string& controller, double seconds, const std::optional<Eigen::Vector2d>& pixel, double slew_us_per_s,
         double command_latency_s, double camera_latency_s, double latency_sigma_s, double dead_zone_us, double exposure_s,
         const std::tuple<double, double, double>& pid, double depth_scale_m, const py::object& on_sample) {
        device::ServoLink& link = board_of(board);
        const PanTiltModel model = device::within_board_limits(calibrated, link.limits());
        capture::Detector detector;
        if (py::isinstance<BuiltinDetector>(detect)) {
          detector = detect.cast<BuiltinDetector>().detect;
        } else {
          detector = [detect, depth_scale_m](const capture::CapturedFrame& frame) {
            const py::object found = detect(frame_of(frame, depth_scale_m));
            return found.is_none() ? std::optional<capture::Detection>() : found.cast<capture::Detection>();
          };
        }
        link.move(model.pan_servo.rest_us(), model.tilt_servo.rest_us());
        link.wait_until_settled(10.0);
        std::unique_ptr<capture::TrackController> c;
        if (controller == "pid") {
          const capture::PidGains g{std::get<0>(pid), std::get<1>(pid), std::get<2>(pid)};
          c = std::make_unique<capture::PixelPid>(model, g, g, pixel, model.pan_servo.rest_us(), model.tilt_servo.rest_us());
        } else if (controller == "pantilt") {
          const capture::TrackerOptions options = tracker_options(pixel, slew_us_per_s, command_latency_s, camera_latency_s,
                                                                  latency_sigma_s, dead_zone_us, exposure_s);
          c = std::make_unique<capture::Tracker>(model, options, model.pan_servo.rest_us(), model.tilt_servo.rest_us(), link.now_s());
        } else {
          throw InputError("run_tracking: controller must be 'pantilt' or 'pid', not '" + controller + "'");
        }
        std::vector<capture::TrackSample> samples;
        capture::TrackLoopOptions run;
        run.duration_s = seconds;
        run.cancelled = interrupted;
        run.on_sample = [&](const capture::TrackSample& sample) {
          samples.push_back(sample);
          if (!on_sample.is_none()) on_sample(sample);
        };
        capture::run_tracking(link, camera, detector, *c, run);
        return samples;
      },
      "camera"_a, "board"_a, "model"_a, "detect"_a, "controller"_a = "pantilt", "seconds"_a = 10.0, "pixel"_a = py::none(),
      "slew_us_per_s"_a = tracking.slew_us_per_s, "command_latency_s"_a = tracking.command_latency_s,
      "camera_latency_s"_a = tracking.camera_latency_s, "latency_sigma_s"_a = tracking.latency_sigma_s,
      "dead_zone_us"_a = tracking.dead_zone_us, "exposure_s"_a = tracking.exposure_s, "pid"_a = std::tuple{0.15, 0.75, 0.005},
      "depth_scale_m"_a = 0.001,
      "on_sample"_a = py::none(),
      "Keeps a target on pixel (default: the principal point) for `seconds` of the board's clock\n"
      "(pt_track; docs/tracking.md): from rest, each frame's detection (detect(frame) -> Detection or\n"
      "None, or a built-in Detector) becomes a world point with the pose at its exposure, is filtered,\n"
      "and the rig is aimed where it will be; controller='pid' runs the hobby baseline (pid: kp, ki,\n"
      "kd). Returns every frame's TrackSample; on_sample(sample) is called after each.");

  py::class_<view::ViewResult>(m, "ViewResult", "view()'s outcome.")
      .def_readonly("frames", &view::ViewResult::frames, "Frames shown.")
      .def_readonly("aims", &view::ViewResult::aims, "Clicks aimed at.")
      .def_readonly("saved", &view::ViewResult::saved, "The frames saved ('s'), in order.");
  const view::ViewOptions shown;
  m.def(
      "view",
      [](capture::Camera& camera, const py::object& board, const PanTiltModel& model, const io::DatasetRig& rig,
         const std::optional<Eigen::Vector2d>& pixel, double range_m, bool correct, double jog_us, double settle_s,
         const std::filesystem::path& save_dir, int frames, const py::object& log, const py::object& warn) {
        view::ViewOptions options;
        options.pixel = pixel;
        options.range_m = range_m;
        options.correct = correct;
        options.jog_us = jog_us;
        options.settle_s = settle_s;
        options.save_dir = save_dir;
        options.frames = frames;
        options.log = log_of(log);
        options.warn = log_of(warn);
        options.cancelled = interrupted;
        return view::run_view(board_of(board), camera, model, rig, options);
      },
      "camera"_a, "board"_a, "model"_a, "rig"_a, "pixel"_a = py::none(), "range_m"_a = shown.range_m,
      "correct"_a = shown.correct, "jog_us"_a = shown.jog_us, "settle_s"_a = shown.settle_s, "save_dir"_a = shown.save_dir,
      "frames"_a = shown.frames, "log"_a = py::none(), "warn"_a = py::none(),
      "Click to aim (pt_view; docs/aiming.md): a window with the camera's image, the board's corners,\n"
      "the calibrated axes and the chosen pixel (default: the principal point). A click puts the\n"
      "clicked point (a board corner; else its depth, else the board's plane, else range_m along\n"
      "its ray) on the pixel, arriving from below; correct=True aims at a clicked corner\n"
      "closed-loop. Keys: arrows or h/l/k/j jog by jog_us, o the overlay, s saves view_NNN.png in\n"
      "save_dir, q or Esc quits; frames > 0 stops after that many. log(line) gets each action\n"
      "(\"click at U,V\", \"aimed at ...\", \"saved PATH\"), warn(line) what a click could not do.\n"
      "Needs a display (X11, or Xvfb). Returns a ViewResult.");
}

}  // namespace pantilt::python
