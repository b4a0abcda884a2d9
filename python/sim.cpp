// The synthetic rigs in Python: the presets (paper, desk, webcam, random) with their known truth,
// the servos' imperfections and the sensor's, and write_dataset() (images, corners.csv,
// truth.yaml) as pt_sim writes it. Writing runs without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "bindings.hpp"
#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/sim/presets.hpp"
#include "pantilt/sim/scenario.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {

void bind_sim(py::module_& m) {
  py::class_<BoardPlacement>(m, "BoardPlacement",
                             "A further board placement: the board at distance_factor times station 0's distance,\n"
                             "turned turn_deg about its vertical to face the camera obliquely.")
      .def(py::init([](double distance_factor, double turn_deg) { return BoardPlacement{distance_factor, turn_deg}; }),
           "distance_factor"_a = 1.0, "turn_deg"_a = 0.0)
      .def_readwrite("distance_factor", &BoardPlacement::distance_factor)
      .def_readwrite("turn_deg", &BoardPlacement::turn_deg);
  m.def("standard_placements", &standard_placements,
        "The placements a live session asks for: half the distance (or as near as the board fits in view), then turned 45 deg either way.");

  py::class_<sim::ServoBehaviour>(m, "ServoBehaviour", "What a simulated hobby servo does beyond its true map.")
      .def(py::init<>())
      .def_readwrite("backlash_us", &sim::ServoBehaviour::backlash_us)
      .def_readwrite("deadband_us", &sim::ServoBehaviour::deadband_us)
      .def_readwrite("jitter_us", &sim::ServoBehaviour::jitter_us);

  py::class_<sim::SensorModel>(m, "SensorModel", "The simulated sensor's imperfections; each switches off on its own.")
      .def(py::init<>())
      .def_readwrite("has_depth", &sim::SensorModel::has_depth)
      .def_readwrite("depth_scale_m", &sim::SensorModel::depth_scale_m)
      .def_readwrite("pixel_sigma_px", &sim::SensorModel::pixel_sigma_px)
      .def_readwrite("depth_noise", &sim::SensorModel::depth_noise)
      .def_readwrite("lateral_sigma_px", &sim::SensorModel::lateral_sigma_px)
      .def_readwrite("holes_per_frame", &sim::SensorModel::holes_per_frame)
      .def_readwrite("dark_square_dropout", &sim::SensorModel::dark_square_dropout)
      .def_readwrite("flying_pixels", &sim::SensorModel::flying_pixels)
      .def_readwrite("image_noise_sigma", &sim::SensorModel::image_noise_sigma)
      .def_readwrite("blur_sigma_px", &sim::SensorModel::blur_sigma_px);

  py::class_<sim::Scenario>(m, "Scenario",
                            "A synthetic rig with known truth and its calibration sweep: `truth` is the rig as it\n"
                            "really is (its servo maps the true ones), pan_nominal and tilt_nominal what its user\n"
                            "believes; the sweep's frames, stations and placements as pt_sim's options set them.")
      .def(py::init<>())
      .def_readwrite("name", &sim::Scenario::name)
      .def_readwrite("seed", &sim::Scenario::seed)
      .def_readwrite("truth", &sim::Scenario::truth)
      .def_readwrite("pan_behaviour", &sim::Scenario::pan_behaviour)
      .def_readwrite("tilt_behaviour", &sim::Scenario::tilt_behaviour)
      .def_readwrite("pan_nominal", &sim::Scenario::pan_nominal)
      .def_readwrite("tilt_nominal", &sim::Scenario::tilt_nominal)
      .def_readwrite("board", &sim::Scenario::board)
      .def_property(
          "world_T_board", [](const sim::Scenario& s) -> Eigen::Matrix4d { return s.world_T_board.matrix(); },
          [](sim::Scenario& s, const Eigen::Matrix4d& m4) { s.world_T_board.matrix() = m4; },
          "Station 0's board pose in the world, a 4x4 array.")
      .def_readwrite("background_z_m", &sim::Scenario::background_z_m)
      .def_readwrite("sensor", &sim::Scenario::sensor)
      .def_readwrite("pan_frames", &sim::Scenario::pan_frames)
      .def_readwrite("tilt_frames", &sim::Scenario::tilt_frames)
      .def_readwrite("mixed_frames", &sim::Scenario::mixed_frames)
      .def_readwrite("stations", &sim::Scenario::stations)
      .def_readwrite("tilt_stations", &sim::Scenario::tilt_stations)
      .def_readwrite("placements", &sim::Scenario::placements);

  m.def("scenario_by_name", &sim::scenario_by_name, "preset"_a, "seed"_a = 1,
        "A preset: 'paper' (the paper's Table 1 rig, RGB-D), 'desk' (RGB-D), 'webcam' (a wide, strongly\n"
        "distorting lens, RGB only) or 'random' (a random rig of the seed). Raises InputError otherwise.");
  m.def("with_straight_servos", &sim::with_straight_servos, "scenario"_a,
        "The scenario with servo maps that do not bend.");
  m.def("paper_model", &sim::paper_model, "The paper's rig (its Table 1) as a PanTiltModel.");
  m.def("random_model", &sim::random_model, "seed"_a, "A random skewed, offset rig.");
  m.def(
      "write_dataset",
      [](const sim::Scenario& scenario, const std::filesystem::path& directory, bool images, unsigned threads) {
        render::DatasetWriteOptions options;
        options.images = images;
        options.threads = threads;
        py::gil_scoped_release release;
        render::write_dataset(scenario, directory, options);
      },
      "scenario"_a, "directory"_a, "images"_a = true, "threads"_a = 0,
      "Writes the scenario's sweep as a dataset directory (rig.yaml, frames.csv, corners.csv, the\n"
      "colour and depth images unless images=False, truth.yaml), as pt_sim does.");
  m.def("dataset_rig", &render::dataset_rig, "scenario"_a, "The rig.yaml the scenario's dataset has.");
}

}  // namespace pantilt::python
