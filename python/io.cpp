// pantilt::io in Python: the calibration file, the dataset directory, OpenCV's and ROS's camera
// files, and URDF. Paths are str or os.PathLike.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/camera_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/urdf.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {

void bind_io(py::module_& m) {
  m.attr("CALIBRATION_FORMAT") = io::kCalibrationFormat;
  m.attr("DATASET_FORMAT") = io::kDatasetFormat;

  py::class_<io::JointEstimate>(m, "JointEstimate", "One joint's 1-sigma uncertainties, as the calibration estimated them.")
      .def(py::init<>())
      .def_readwrite("sigma_direction_deg", &io::JointEstimate::sigma_direction_deg)
      .def_readwrite("sigma_point_mm", &io::JointEstimate::sigma_point_mm)
      .def_readwrite("sigma_gain_pct", &io::JointEstimate::sigma_gain_pct, "NaN when the gain was not estimated.")
      .def_readwrite("bend_deg", &io::JointEstimate::bend_deg,
                     "A bending map's largest departure from its tangent at rest (signed); NaN for a line.")
      .def_readwrite("sigma_bend_deg", &io::JointEstimate::sigma_bend_deg)
      .def_readwrite("sigma_settle_deg", &io::JointEstimate::sigma_settle_deg,
                     "The servo's own scatter about its map, move to move; NaN when not estimated.")
      .def_readwrite("sweep_bow_deg", &io::JointEstimate::sweep_bow_deg,
                     "The sweep's own bow (its term of degree 2 at the farthest move); NaN when not measured.")
      .def_readwrite("sigma_sweep_bow_deg", &io::JointEstimate::sigma_sweep_bow_deg)
      .def_readwrite("sweep_s_bend_deg", &io::JointEstimate::sweep_s_bend_deg,
                     "The sweep's own S-bend (its term of degree 3 at the farthest move); NaN when not measured.")
      .def_readwrite("sigma_sweep_s_bend_deg", &io::JointEstimate::sigma_sweep_s_bend_deg);

  py::class_<io::CameraEstimate>(m, "CameraEstimate", "Where the intrinsics came from, and their 1-sigma when fitted.")
      .def(py::init<>())
      .def_readwrite("source", &io::CameraEstimate::source, "given, refined, estimated or nominal")
      .def_readwrite("sigma", &io::CameraEstimate::sigma,
                     "1-sigma of fx, fy, cx, cy (px), k1, k2, p1, p2, k3 (0: held), or None.")
      .def_readwrite("sigma_projection_rms_px", &io::CameraEstimate::sigma_projection_rms_px,
                     "The projection's 1-sigma over the image, RMS (px); NaN when not known.")
      .def_readwrite("sigma_projection_max_px", &io::CameraEstimate::sigma_projection_max_px)
      .def_readwrite("covariance", &io::CameraEstimate::covariance,
                     "The intrinsics' 9 x 9 covariance (fx, fy, cx, cy, k1, k2, p1, p2, k3), or None.");

  py::class_<io::LearnedNoise>(m, "LearnedNoise", "The learned noise model's components (mm) and their 1-sigma.")
      .def(py::init<>())
      .def_readwrite("lateral_px", &io::LearnedNoise::lateral_px)
      .def_readwrite("sigma_lateral_px", &io::LearnedNoise::sigma_lateral_px)
      .def_readwrite("lateral_mm", &io::LearnedNoise::lateral_mm)
      .def_readwrite("sigma_lateral_mm", &io::LearnedNoise::sigma_lateral_mm)
      .def_readwrite("depth_mm", &io::LearnedNoise::depth_mm)
      .def_readwrite("sigma_depth_mm", &io::LearnedNoise::sigma_depth_mm)
      .def_readwrite("depth_mm_per_m2", &io::LearnedNoise::depth_mm_per_m2)
      .def_readwrite("sigma_depth_mm_per_m2", &io::LearnedNoise::sigma_depth_mm_per_m2)
      .def_readwrite("fits", &io::LearnedNoise::fits);
  py::class_<io::FitSummary>(m, "FitSummary", "How the calibration was made (the file's fit: section).")
      .def(py::init<>())
      .def_readwrite("method", &io::FitSummary::method)
      .def_readwrite("dataset", &io::FitSummary::dataset)
      .def_readwrite("date", &io::FitSummary::date, "ISO 8601, UTC")
      .def_readwrite("tool", &io::FitSummary::tool)
      .def_readwrite("frames", &io::FitSummary::frames)
      .def_readwrite("corners", &io::FitSummary::corners)
      .def_readwrite("outlier_corners", &io::FitSummary::outlier_corners)
      .def_readwrite("outlier_frames", &io::FitSummary::outlier_frames)
      .def_readwrite("rms_residual_mm", &io::FitSummary::rms_residual_mm)
      .def_readwrite("rms_residual_px", &io::FitSummary::rms_residual_px, "bundle: the corners' pixel residuals; else None.")
      .def_readwrite("noise", &io::FitSummary::noise, "learned, rgbd, isotropic or own covariances")
      .def_readwrite("noise_learned", &io::FitSummary::learned_noise, "learned: a LearnedNoise; else None.");

  py::class_<io::Calibration>(m, "Calibration",
                              "What a calibration file holds: the model, and when a calibration made it, the\n"
                              "uncertainties (camera, pan, tilt) and the fit summary (None otherwise).")
      .def(py::init<>())
      .def(py::init<const PanTiltModel&>(), "model"_a)
      .def_readwrite("model", &io::Calibration::model)
      .def_readwrite("camera", &io::Calibration::camera)
      .def_readwrite("pan", &io::Calibration::pan)
      .def_readwrite("tilt", &io::Calibration::tilt)
      .def_readwrite("fit", &io::Calibration::fit);
  py::implicitly_convertible<PanTiltModel, io::Calibration>();

  m.def("model_uncertainty", &io::model_uncertainty, "calibration"_a,
        "The calibration's uncertainties as aim(..., uncertainty=) predicts its error from them; None\n"
        "when the file has none (a nominal or hand-written model).");

  m.def("read_calibration", &io::read_calibration, "path"_a,
        "Reads a calibration file (docs/calibration-file.md). Raises FileError when it cannot be read,\n"
        "InputError naming the file, line and key when its content is not a valid calibration.");
  m.def("parse_calibration", &io::parse_calibration, "yaml_text"_a, "source_name"_a = "<text>",
        "The calibration in YAML text; source_name stands for the file in messages.");
  m.def("format_calibration", &io::format_calibration, "calibration"_a,
        "The YAML text of a calibration (or a PanTiltModel); numbers read back exactly.");
  m.def("write_calibration", &io::write_calibration, "path"_a, "calibration"_a,
        "Writes a calibration (or a PanTiltModel) atomically: a failure leaves any earlier file whole.");

  py::class_<io::DatasetRig, NominalRig>(m, "DatasetRig", "rig.yaml: the nominal rig, the depth scale.")
      .def(py::init<>())
      .def_readwrite("depth_scale_m", &io::DatasetRig::depth_scale_m)
      .def_readwrite("intrinsics_given", &io::DatasetRig::intrinsics_given,
                     "rig.yaml gave fx, fy, cx, cy (else the calibration estimates them).");
  py::class_<io::DatasetFrame>(m, "DatasetFrame", "A row of frames.csv: the commanded pulses and the images.")
      .def(py::init<>())
      .def_readwrite("frame", &io::DatasetFrame::frame)
      .def_readwrite("pan_us", &io::DatasetFrame::pan_us)
      .def_readwrite("tilt_us", &io::DatasetFrame::tilt_us)
      .def_readwrite("color", &io::DatasetFrame::color, "Relative path; empty without images.")
      .def_readwrite("depth", &io::DatasetFrame::depth, "Relative path; empty for RGB only.")
      .def_readwrite("station", &io::DatasetFrame::station);
  py::class_<io::DatasetCorner>(m, "DatasetCorner", "A row of corners.csv: a corner's 3D position in a frame (m).")
      .def(py::init<>())
      .def_readwrite("frame", &io::DatasetCorner::frame)
      .def_readwrite("row", &io::DatasetCorner::row)
      .def_readwrite("col", &io::DatasetCorner::col)
      .def_readwrite("camera_m", &io::DatasetCorner::camera_m);
  py::class_<io::Dataset>(m, "Dataset", "A dataset directory (docs/dataset-format.md).")
      .def(py::init<>())
      .def_property_readonly("directory", [](const io::Dataset& d) { return d.directory; })
      .def_readwrite("rig", &io::Dataset::rig)
      .def_readwrite("frames", &io::Dataset::frames)
      .def_readwrite("has_corners", &io::Dataset::has_corners)
      .def_readwrite("corners", &io::Dataset::corners)
      .def_readwrite("rest_frame", &io::Dataset::rest_frame, "The index in `frames` of the first rest frame, or -1.")
      .def("has_images", &io::Dataset::has_images);
  m.def(
      "read_dataset",
      [](const std::filesystem::path& directory, bool require_rest_frame, bool check_images) {
        io::DatasetReadOptions options;
        options.require_rest_frame = require_rest_frame;
        options.check_images = check_images;
        return io::read_dataset(directory, options);
      },
      "directory"_a, "require_rest_frame"_a = true, "check_images"_a = true,
      "Reads rig.yaml, frames.csv and corners.csv (when present) of a dataset directory, checking\n"
      "that the images it names exist; errors name the file, line and field.");

  // A dataset of one's own (a corner detector's 3D corners, say): the files' texts, written
  // with write_file_atomically().
  m.def("read_rig", &io::read_rig, "path"_a, "A rig.yaml on its own.");
  m.def("parse_rig", &io::parse_rig, "yaml_text"_a, "source_name"_a = "rig.yaml");
  m.def("parse_frames", &io::parse_frames, "csv_text"_a, "source_name"_a = "frames.csv");
  m.def("format_rig", &io::format_rig, "rig"_a, "rig.yaml's text.");
  m.def("format_frames", &io::format_frames, "frames"_a, "frames.csv's text (a list of DatasetFrame).");
  m.def("format_corners", &io::format_corners, "corners"_a, "corners.csv's text (a list of DatasetCorner).");
  m.def("frame_image_name", &io::frame_image_name, "folder"_a, "frame"_a,
        "The conventional relative path of a frame's image: 'color/frame_007.png'.");
  m.def("write_file_atomically", &io::write_file_atomically, "path"_a, "content"_a,
        "Writes text atomically (a temporary file renamed over the target): a failure leaves any\n"
        "earlier file whole.");

  m.def("read_camera_file", &io::read_camera_file, "path"_a,
        "The camera in an OpenCV FileStorage YAML (as its calibration sample writes) or ROS camera_info YAML.");
  m.def("format_opencv_camera", &io::format_opencv_camera, "camera"_a,
        "The camera in OpenCV's FileStorage YAML (%YAML:1.0, !!opencv-matrix), which cv2.FileStorage reads.");
  m.def("write_opencv_camera", &io::write_opencv_camera, "path"_a, "camera"_a);

  m.def(
      "format_urdf",
      [](const PanTiltModel& model, const std::string& prefix, const std::string& robot_name, double effort_n_m,
         double velocity_rad_s) {
        io::UrdfOptions options;
        options.prefix = prefix;
        options.robot_name = robot_name;
        options.effort_n_m = effort_n_m;
        options.velocity_rad_s = velocity_rad_s;
        return io::format_urdf(model, options);
      },
      "model"_a, "prefix"_a = "", "robot_name"_a = io::UrdfOptions{}.robot_name,
      "effort_n_m"_a = io::UrdfOptions{}.effort_n_m, "velocity_rad_s"_a = io::UrdfOptions{}.velocity_rad_s,
      "The rig as URDF in REP 103/105 axes: <prefix>base_link (the camera at rest, x forward, z up),\n"
      "the pan and tilt revolute joints as calibrated, <prefix>camera_link and\n"
      "<prefix>camera_optical_frame (OpenCV's axes). Raises InputError for a prefix or name that is\n"
      "not a ROS name, or a limit that is not positive.");
}

}  // namespace pantilt::python
