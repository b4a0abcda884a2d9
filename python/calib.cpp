// Calibrating in Python: calibrate_dataset() and detect_dataset() with every option pt_calibrate
// has (the same names and defaults: pipeline::DatasetChoices), and what they give: the board
// search's frames and corners, the result with the 1-sigma uncertainties, the residuals and
// the servo samples. The search and the fit run without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <type_traits>

#include "bindings.hpp"
#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"
#include "pantilt/report/dataset_report.hpp"
#include "pantilt/version.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {

namespace {

/// Called from the frame search's threads after each frame (with or without a Python progress
/// callback) and by the fit at each solver iteration (stop_asked): each call takes the GIL,
/// calls the callback when there is one (progress(done, total) for the search,
/// progress(iterations, 0) for the fit) and checks for signals (Ctrl-C), so a
/// KeyboardInterrupt stops the search within a frame and the fit within an iteration. The
/// first exception is kept and the work stopped (pantilt::Cancelled); it is raised once the
/// GIL is back.
struct Progress {
  py::object callback;
  std::mutex mutex;
  std::exception_ptr failure;
  int iterations = 0;  ///< the fit's, so far

  void operator()(int done, int total) {
    if (ask([&] { callback(done, total); })) throw Cancelled("stopped from Python");
  }
  bool stop_asked() {
    return ask([&] { callback(++iterations, 0); });
  }

 private:
  /// Whether to stop: `call` (with the GIL) raised, or a signal is pending, now or before.
  template <typename Call>
  bool ask(const Call& call) {
    const std::lock_guard<std::mutex> lock(mutex);
    if (!failure) {
      py::gil_scoped_acquire gil;
      try {
        if (callback) call();
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } catch (...) {
        failure = std::current_exception();
      }
    }
    return bool(failure);
  }
};

/// pantilt.ProgressBar: a one-line bar on a stream (sys.stderr by default) for
/// progress(done, total): "searching the frames 12/45 [######....]", then "fitting:
/// iteration 37"; close() ends the line. Silent when the stream is not a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(py::object stream) : stream_(stream.is_none() ? py::module_::import("sys").attr("stderr") : stream) {
    const py::object isatty = py::getattr(stream_, "isatty", py::none());
    try {
      on_ = !isatty.is_none() && py::bool_(isatty());
    } catch (const py::error_already_set&) {
      on_ = false;  // a closed or odd stream: no bar rather than a failed calibration
    }
  }
  void operator()(int done, int total) {
    if (!on_) return;
    std::string line;
    if (total > 0) {
      constexpr int kWidth = 30;
      const int filled = int(std::lround(double(kWidth) * std::clamp(done, 0, total) / total));
      line = "searching the frames " + std::to_string(done) + "/" + std::to_string(total) + " [" +
             std::string(std::size_t(filled), '#') + std::string(std::size_t(kWidth - filled), '.') + "]";
    } else {
      line = "fitting: iteration " + std::to_string(done);
    }
    // Padded over a longer line before it.
    const std::size_t width = std::max(line.size(), shown_);
    shown_ = line.size();
    line.resize(width, ' ');
    write("\r" + line);
  }
  void close() {
    if (on_ && shown_ > 0) write("\n");
    shown_ = 0;
  }
  bool on() const { return on_; }

 private:
  void write(const std::string& text) {
    stream_.attr("write")(text);
    stream_.attr("flush")();
  }
  py::object stream_;
  bool on_ = false;
  std::size_t shown_ = 0;
};

/// calibrate_dataset() or detect_dataset() (`work`) with every option pt_calibrate has, under
/// its names and defaults: the work runs without the GIL; progress is called with it, and the
/// warnings are issued as RuntimeWarning after.
template <typename Done, Done (*work)(const std::filesystem::path&, const pipeline::DatasetOptions&)>
Done with_dataset(const std::filesystem::path& directory, const std::string& method, const std::string& intrinsics,
                  const std::string& servo_maps, const std::string& noise, double pixel_sigma_px, double sigma_mm,
                  const std::string& mode, bool corners_only, const std::optional<std::filesystem::path>& camera_file,
                  unsigned threads, bool strict, const py::object& progress) {
  pipeline::DatasetChoices choices;
  choices.method = method;
  choices.intrinsics = intrinsics;
  choices.servo_maps = servo_maps;
  choices.noise = noise;
  choices.pixel_sigma_px = pixel_sigma_px;
  choices.sigma_mm = sigma_mm;
  choices.mode = mode;
  choices.corners_only = corners_only;
  if (camera_file) choices.camera_file = camera_file->string();
  choices.threads = threads;
  choices.strict = strict;
  choices.interface = pipeline::Interface::python;
  pipeline::DatasetOptions options = pipeline::dataset_options(choices);
  auto reporter = std::make_shared<Progress>();
  // "bar" (the default): a ProgressBar on stderr, silent when it is not a terminal.
  py::object callback = progress;
  if (py::isinstance<py::str>(progress)) {
    if (progress.cast<std::string>() != "bar") {
      throw InputError("progress='" + progress.cast<std::string>() + "': 'bar', None or a callable progress(done, total)");
    }
    callback = py::module_::import("pantilt").attr("ProgressBar")();
    if (!callback.attr("on").cast<bool>()) callback = py::none();
  }
  if (!callback.is_none()) reporter->callback = callback;
  // The bar's line ends however the work ends.
  struct CloseBar {
    py::object bar;
    ~CloseBar() {
      if (bar && py::hasattr(bar, "close")) {
        try {
          bar.attr("close")();
        } catch (const py::error_already_set&) {
        }
      }
    }
  } close_bar{callback.is_none() ? py::object() : callback};
  options.progress = [reporter](int done, int total) { (*reporter)(done, total); };
  options.fit.cancelled = [reporter] { return reporter->stop_asked(); };
  std::vector<std::string> warnings;
  options.warning = [&warnings](const std::string& warning) { warnings.push_back(warning); };
  std::optional<Done> done;
  try {
    py::gil_scoped_release release;
    done = work(directory, options);
  } catch (const Cancelled&) {
    if (!reporter->failure) throw;
  }
  if (reporter->failure) std::rethrow_exception(reporter->failure);
  if constexpr (std::is_same_v<Done, pipeline::DatasetCalibration>) {
    const std::vector<std::string> phrased = pipeline::warnings(done->result, pipeline::Interface::python);
    warnings.insert(warnings.end(), phrased.begin(), phrased.end());
  }
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& warning : warnings) warn(warning, py::handle(PyExc_RuntimeWarning));
  return std::move(*done);
}

}  // namespace

void bind_calib(py::module_& m) {
  py::class_<ProgressBar>(m, "ProgressBar",
                          "A one-line progress bar for calibrate_dataset(progress=...): the frames searched, then\n"
                          "the fit's iterations, on `stream` (sys.stderr by default); silent when the stream is not\n"
                          "a terminal. progress='bar', the default, is ProgressBar().")
      .def(py::init<py::object>(), "stream"_a = py::none())
      .def("__call__", &ProgressBar::operator(), "done"_a, "total"_a)
      .def("close", &ProgressBar::close, "Ends the bar's line.")
      .def_property_readonly("on", &ProgressBar::on, "Whether it draws (the stream is a terminal).");
  py::class_<calib::JointUncertainty>(m, "JointUncertainty", "One joint's 1-sigma uncertainties.")
      .def_readonly("direction_deg", &calib::JointUncertainty::direction_deg)
      .def_readonly("point_mm", &calib::JointUncertainty::point_mm, "Of the axis' point nearest the origin.")
      .def_readonly("gain_pct", &calib::JointUncertainty::gain_pct, "Of the servo gain, relative (%).")
      .def_readonly("bend_deg", &calib::JointUncertainty::bend_deg, "The map's largest bend from its tangent at rest.")
      .def_readonly("bend_sigma_deg", &calib::JointUncertainty::bend_sigma_deg)
      .def_readonly("sweep_bow_deg", &calib::JointUncertainty::sweep_bow_deg,
                    "The sweep's own bow, whatever the map: its term of degree 2 at the farthest move.")
      .def_readonly("sweep_bow_sigma_deg", &calib::JointUncertainty::sweep_bow_sigma_deg)
      .def_readonly("sweep_s_bend_deg", &calib::JointUncertainty::sweep_s_bend_deg,
                    "The sweep's own S-bend, whatever the map: its term of degree 3 at the farthest move.")
      .def_readonly("sweep_s_bend_sigma_deg", &calib::JointUncertainty::sweep_s_bend_sigma_deg);
  py::class_<calib::PlacementForecast>(m, "PlacementForecast",
                                       "What the three standard placements would make of a camera from one placement.")
      .def_readonly("placements", &calib::PlacementForecast::placements, "as pt_sim --placements takes them")
      .def_readonly("count", &calib::PlacementForecast::count)
      .def_readonly("frames", &calib::PlacementForecast::frames)
      .def_readonly("projection_rms_px", &calib::PlacementForecast::projection_rms_px)
      .def_readonly("point_mm", &calib::PlacementForecast::point_mm)
      .def_readonly("direction_deg", &calib::PlacementForecast::direction_deg);
  py::class_<calib::DiagonalForecast>(m, "DiagonalForecast",
                                      "What more diagonal poses at the one placement would make of the camera "
                                      "(pipeline's forecast from the fit's own camera, rig and noise).")
      .def_readonly("poses", &calib::DiagonalForecast::poses, "the diagonal poses of the forecast sweep (live: --mixed-frames)")
      .def_readonly("frames", &calib::DiagonalForecast::frames)
      .def_readonly("projection_rms_px", &calib::DiagonalForecast::projection_rms_px)
      .def_readonly("point_mm", &calib::DiagonalForecast::point_mm)
      .def_readonly("direction_deg", &calib::DiagonalForecast::direction_deg);
  py::class_<calib::CameraUncertainty>(m, "CameraUncertainty", "The intrinsics' 1-sigma when the fit refined them.")
      .def_readonly("fx_px", &calib::CameraUncertainty::fx_px)
      .def_readonly("fy_px", &calib::CameraUncertainty::fy_px)
      .def_readonly("cx_px", &calib::CameraUncertainty::cx_px)
      .def_readonly("cy_px", &calib::CameraUncertainty::cy_px)
      .def_readonly("distortion", &calib::CameraUncertainty::distortion, "k1, k2, p1, p2, k3 (0 when held).")
      .def_property_readonly(
          "projection_sigma_px", [](const calib::CameraUncertainty& u) { return u.projection.sigma_px; },
          "The projection's 1-sigma (px) over a 33 x 19 grid of the image: [row j, column i] at pixel\n"
          "(width * i / 32, height * j / 18).")
      .def_property_readonly("projection_rms_px", [](const calib::CameraUncertainty& u) { return u.projection.rms_px; })
      .def_property_readonly("projection_max_px", [](const calib::CameraUncertainty& u) { return u.projection.max_px; })
      .def_readonly("covariance", &calib::CameraUncertainty::covariance,
                    "The intrinsics' 9 x 9 covariance (fx, fy, cx, cy, k1, k2, p1, p2, k3; held terms 0).")
      .def_readonly("with_placements", &calib::CameraUncertainty::with_placements,
                    "PlacementForecast when pt_calibrate's pipeline forecast further placements, else None.")
      .def_readonly("with_diagonals", &calib::CameraUncertainty::with_diagonals,
                    "DiagonalForecast when pt_calibrate's pipeline forecast more diagonal poses, else None.");
  py::class_<calib::FrameResidual>(m, "FrameResidual", "One frame's residuals against the fitted rig.")
      .def_readonly("frame", &calib::FrameResidual::frame)
      .def_readonly("rms_mm", &calib::FrameResidual::rms_mm)
      .def_readonly("outliers", &calib::FrameResidual::outliers)
      .def_readonly("corner_mm", &calib::FrameResidual::corner_mm, "Each corner's |measured - model| (mm).")
      .def_property_readonly("corner_seen_px", [](const calib::FrameResidual& r) { return rows(r.corner_seen_px); },
                             "Where each corner was seen, an N x 2 array (px).")
      .def_property_readonly("corner_residual_px", [](const calib::FrameResidual& r) { return rows(r.corner_residual_px); },
                             "Each corner's seen - model, an N x 2 array (px).");
  py::class_<calib::ServoSample>(m, "ServoSample",
                                 "A servo move as the fit recovered it: its pulse, the angle recovered and its\n"
                                 "residual from the fitted map.")
      .def_readonly("pulse_us", &calib::ServoSample::pulse_us)
      .def_readonly("approach", &calib::ServoSample::approach, "+1 arrived from below, -1 from above.")
      .def_readonly("station", &calib::ServoSample::station)
      .def_readonly("angle_rad", &calib::ServoSample::angle_rad)
      .def_readonly("residual_rad", &calib::ServoSample::residual_rad);
  py::class_<calib::NoiseComponents>(m, "NoiseComponents",
                                     "The learned noise model's parts, each a sigma: lateral (lateral_px z / fx)^2 +\n"
                                     "lateral_m^2 across the viewing ray, depth depth_m^2 + (depth_per_m2 z^2)^2 along the\n"
                                     "optical axis.")
      .def_readonly("lateral_px", &calib::NoiseComponents::lateral_px)
      .def_readonly("lateral_m", &calib::NoiseComponents::lateral_m)
      .def_readonly("depth_m", &calib::NoiseComponents::depth_m)
      .def_readonly("depth_per_m2", &calib::NoiseComponents::depth_per_m2);
  py::class_<calib::NoiseEstimate>(m, "NoiseEstimate", "The learned noise model as the fit ended.")
      .def_readonly("components", &calib::NoiseEstimate::components)
      .def_readonly("sigma", &calib::NoiseEstimate::sigma, "Each component's 1-sigma.")
      .def_readonly("fits", &calib::NoiseEstimate::fits);

  py::class_<calib::HeldTest>(m, "HeldTest",
                              "What freeing a quantity the bundle fit held would do (Rao's score test at the\n"
                              "solution): statistic is a chi-square of dof when the held value is right.")
      .def_property_readonly("quantity", [](const calib::HeldTest& t) { return std::string(calib::to_string(t.quantity)); },
                             "focal length, principal point, radial distortion, tangential distortion, k3, square size,\n"
                             "rest pulse.")
      .def_property_readonly("servo", [](const calib::HeldTest& t) { return std::string(calib::to_string(t.servo)); },
                             "rest pulse: whose (pan, tilt).")
      .def_readonly("dof", &calib::HeldTest::dof)
      .def_readonly("statistic", &calib::HeldTest::statistic)
      .def_readonly("explained", &calib::HeldTest::explained, "The share of the residuals freeing it would take up.")
      .def_readonly("given", &calib::HeldTest::given, "The held values.")
      .def_readonly("suggested", &calib::HeldTest::suggested, "Where one step of the freed quantity takes them.")
      .def_readonly("sigma", &calib::HeldTest::sigma, "Their 1-sigma.");

  py::class_<calib::Result>(m, "CalibrationResult", "The fitted rig, its uncertainties and residuals.")
      .def_readonly("model", &calib::Result::model)
      .def_readonly("pan", &calib::Result::pan)
      .def_readonly("tilt", &calib::Result::tilt)
      .def_property_readonly("method", [](const calib::Result& r) { return std::string(calib::to_string(r.method)); })
      .def_readonly("frames_used", &calib::Result::frames_used)
      .def_readonly("corners_used", &calib::Result::corners_used)
      .def_readonly("outlier_corners", &calib::Result::outlier_corners)
      .def_readonly("outlier_frames", &calib::Result::outlier_frames)
      .def_readonly("rms_residual_mm", &calib::Result::rms_residual_mm)
      .def_readonly("rms_residual_px", &calib::Result::rms_residual_px, "bundle: the corners' pixel residuals.")
      .def_readonly("camera", &calib::Result::camera, "CameraUncertainty when the fit refined the intrinsics, else None.")
      .def_readonly("reduced_chi_square", &calib::Result::reduced_chi_square)
      .def_property_readonly("noise", [](const calib::Result& r) { return std::string(calib::to_string(r.noise)); },
                             "The corners' noise model: learned (--noise auto), rgbd or isotropic.")
      .def_readonly("learned_noise", &calib::Result::learned_noise, "learned: a NoiseEstimate; else None.")
      .def_readonly("warnings", &calib::Result::warnings)
      .def_readonly("held_tests", &calib::Result::held_tests, "bundle: a HeldTest per quantity the fit held.")
      .def_readonly("frames", &calib::Result::frames, "A FrameResidual per frame used.")
      .def_property_readonly("pan_samples", [](const calib::Result& r) { return r.servo_samples[0]; })
      .def_property_readonly("tilt_samples", [](const calib::Result& r) { return r.servo_samples[1]; })
      .def_readonly("iterations", &calib::Result::iterations);

  py::class_<vision::FrameCorners>(m, "FrameCorners", "One frame of a dataset's board search.")
      .def_readonly("frame", &vision::FrameCorners::frame)
      .def_readonly("used", &vision::FrameCorners::used, "Whether its corners are in the calibration input.")
      .def_readonly("warning", &vision::FrameCorners::warning, "Why it was skipped, naming its file.")
      .def_readonly("detector", &vision::FrameCorners::detector, "The OpenCV detector that found the board.")
      .def_property_readonly("pixels", [](const vision::FrameCorners& f) { return rows(f.pixels); },
                             "The board's corners in the image, an N x 2 array (u, v in px), row * cols + col.")
      .def_readonly("corners", &vision::FrameCorners::corners, "Its 3D corners (DatasetCorner).")
      .def_readonly("dropped_corners", &vision::FrameCorners::dropped_corners,
                    "RGB-D: corners left out for want of depth.");

  py::class_<pipeline::DatasetDetection>(m, "DatasetDetection",
                                         "detect_dataset(): the dataset read and its corners, found in the images\n"
                                         "or read from corners.csv, not yet calibrated.")
      .def_readonly("dataset", &pipeline::DatasetDetection::dataset)
      .def_property_readonly("from_images", [](const pipeline::DatasetDetection& d) { return d.input.from_images; })
      .def_property_readonly("corners", [](const pipeline::DatasetDetection& d) { return d.input.corners; },
                             "The corners calibrated from (DatasetCorner; format_corners() writes corners.csv).")
      .def_property_readonly("frames", [](const pipeline::DatasetDetection& d) { return d.input.found.frames; },
                             "from_images: a FrameCorners per dataset frame, in its order.")
      .def_property_readonly("frames_used", [](const pipeline::DatasetDetection& d) { return d.input.found.frames_used; })
      .def_property_readonly("source", [](const pipeline::DatasetDetection& d) { return d.input.source; },
                             "Where the corners came from, as pt_calibrate prints it.")
      .def_property_readonly("camera_source",
                             [](const pipeline::DatasetDetection& d) { return std::string(io::to_string(d.input.camera_source)); });

  py::class_<pipeline::DatasetCalibration, pipeline::DatasetDetection>(
      m, "DatasetCalibration", "calibrate_dataset(): detect_dataset()'s detection and the calibration result.")
      .def_property_readonly("result", [](const pipeline::DatasetCalibration& c) { return c.result; })
      .def_property_readonly("model", [](const pipeline::DatasetCalibration& c) { return c.result.model; },
                             "result.model: the calibrated rig.")
      .def(
          "calibration",
          [](const pipeline::DatasetCalibration& c, const std::string& tool, const std::optional<std::string>& date) {
            return pipeline::calibration_record(c, tool, date ? *date : io::utc_timestamp());
          },
          "tool"_a = std::string("pantilt (Python) ") + kVersion, "date_utc"_a = py::none(),
          "The calibration file's content (write_calibration() writes it), as pt_calibrate records it;\n"
          "date_utc defaults to now.")
      .def("__str__", &report::dataset_summary, "The summary pt_calibrate prints: the corners' source, then the fit.");
  m.def(
      "report",
      [](const pipeline::DatasetCalibration& calibrated, const std::filesystem::path& directory) {
        io::AtomicWrites writes;
        report::stage_dataset_report(writes, directory, calibrated, report::dataset_summary(calibrated));
        writes.commit();
      },
      "calibration"_a, "directory"_a, py::call_guard<py::gil_scoped_release>(),
      "Writes directory/report.png and directory/report.txt of a calibrate_dataset() result, as\n"
      "pt_calibrate --report-dir does (docs/calibration.md: what each panel shows); report.txt is\n"
      "str(calibration). Creates the directory; FileError when it cannot write (nothing half-written).");

  const pipeline::DatasetChoices defaults;
  const auto def_dataset = [&](const char* name, auto* function, const std::string& doc) {
    m.def(name, function, "directory"_a, "method"_a = defaults.method, "intrinsics"_a = defaults.intrinsics,
          "servo_maps"_a = defaults.servo_maps, "noise"_a = defaults.noise, "pixel_sigma_px"_a = defaults.pixel_sigma_px,
          "sigma_mm"_a = defaults.sigma_mm, "mode"_a = defaults.mode, "corners_only"_a = defaults.corners_only,
          "camera_file"_a = py::none(), "threads"_a = defaults.threads, "strict"_a = defaults.strict,
          "progress"_a = "bar", doc.c_str());
  };
  const std::string options =
      "  method      auto (bundle for images, rigid for corners.csv), bundle, rigid, refined, joint, linear\n"
      "  intrinsics  auto, fixed, refine (bundle), estimate\n"
      "  servo_maps  curve (bent where the moves show it) or line\n"
      "  noise       auto, rgbd or isotropic (pixel_sigma_px, sigma_mm)\n"
      "  mode        images: auto, rgbd (depth) or rgb (PnP); corners_only: corners.csv even with images\n"
      "  camera_file intrinsics from an OpenCV or ROS camera file instead of rig.yaml's\n"
      "  threads     frames searched in parallel (0: one per core)\n"
      "  strict      any warning is an error: StrictError, listing them, instead of a result\n"
      "  progress    'bar' (a ProgressBar on stderr when it is a terminal), None, or a callable:\n"
      "              progress(done, total) while the frames are searched, progress(iterations, 0)\n"
      "              at each of the fit's solver iterations\n";
  def_dataset("calibrate_dataset", &with_dataset<pipeline::DatasetCalibration, pipeline::calibrate_dataset>,
              "Calibrates both axes and both servo maps from a dataset directory, as pt_calibrate --dataset\n"
              "does (docs/calibration.md), with the same options:\n" +
                  options +
                  "Warnings (skipped frames, extrapolated maps, moves left out of a servo map) are issued as\n"
                  "RuntimeWarning. Returns a DatasetCalibration: .model, .result (uncertainties, residuals),\n"
                  ".calibration() for write_calibration(). Raises InputError or FileError naming the file,\n"
                  "line and field.");
  def_dataset("detect_dataset", &with_dataset<pipeline::DatasetDetection, pipeline::detect_dataset>,
              "Reads a dataset directory and finds the board in its images (or reads corners.csv), as\n"
              "pt_calibrate --detect-only does, without the fit: for checking a camera set-up. The same\n"
              "options as calibrate_dataset (the fit's are checked, not used):\n" +
                  options +
                  "Skipped frames are issued as RuntimeWarning. Returns a DatasetDetection: .frames (a\n"
                  "FrameCorners each), .corners (format_corners() writes corners.csv), .source.");
}

}  // namespace pantilt::python
