// pantilt::core in Python: RotationAxis, ServoMap, PinholeCamera, PanTiltModel and its forward
// kinematics, aim() and track(). Vectors are numpy arrays (pybind11/eigen.h); transforms are
// 4x4 arrays.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>

#include "bindings.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/core/checkerboard.hpp"
#include "pantilt/core/nominal_rig.hpp"
#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/io/number_format.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace pantilt::python {

namespace {

AimSolver solver_from_string(const std::string& name) {
  for (AimSolver solver : {AimSolver::newton, AimSolver::jacobian_transpose, AimSolver::ideal}) {
    if (name == to_string(solver)) return solver;
  }
  throw InputError("solver must be newton, jacobian-transpose or ideal, not '" + name + "'");
}

/// `from_`: None (the rest pose), a JointAngles or a (pan_rad, tilt_rad) pair.
JointAngles joint_angles(const py::object& value, const char* name = "from_") {
  if (value.is_none()) return {};
  if (py::isinstance<JointAngles>(value)) return value.cast<JointAngles>();
  try {
    const auto pair = value.cast<std::pair<double, double>>();
    return {pair.first, pair.second};
  } catch (const py::cast_error&) {
    throw InputError(std::string(name) + " must be a JointAngles or (pan_rad, tilt_rad), not " +
                     std::string(py::repr(value)));
  }
}

/// A vector argument of N numbers (a list, tuple or numpy array), or InputError naming it and
/// saying what it holds, instead of pybind11's list of every overload's signature.
template <int N>
Eigen::Matrix<double, N, 1> numbers_argument(const py::object& value, const char* name, const char* what) {
  const auto fail = [&] {
    throw InputError(std::string(name) + " must be " + std::to_string(N) + " numbers (" + what + "), not " +
                     std::string(py::repr(value)));
  };
  if (value.is_none() || py::isinstance<py::str>(value)) fail();
  py::array_t<double, py::array::c_style | py::array::forcecast> array;
  try {
    array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  } catch (const py::error_already_set&) {
    fail();
  }
  if (!array || array.ndim() != 1 || array.size() != N) fail();
  return Eigen::Map<const Eigen::Matrix<double, N, 1>>(array.data());
}

AimOptions aim_options(const std::optional<Eigen::Vector2d>& pixel, const std::string& solver, const py::object& from,
                       double tolerance_m, int max_iterations) {
  AimOptions options;
  options.pixel = pixel;
  options.solver = solver_from_string(solver);
  options.from = joint_angles(from);
  options.tolerance_m = tolerance_m;
  options.max_iterations = max_iterations;
  return options;
}

std::string vector_text(const Eigen::Vector3d& v) {
  return "[" + io::shortest_decimal(v.x()) + ", " + io::shortest_decimal(v.y()) + ", " + io::shortest_decimal(v.z()) + "]";
}

std::string camera_text(const PinholeCamera& c) {
  std::string distortion;
  for (const double k : c.distortion) distortion += (distortion.empty() ? "" : ", ") + io::shortest_decimal(k);
  return "PinholeCamera(width=" + std::to_string(c.width) + ", height=" + std::to_string(c.height) +
         ", fx=" + io::shortest_decimal(c.fx) + ", fy=" + io::shortest_decimal(c.fy) + ", cx=" + io::shortest_decimal(c.cx) +
         ", cy=" + io::shortest_decimal(c.cy) + ", distortion=[" + distortion + "])";
}

}  // namespace

void bind_core(py::module_& m) {
  py::class_<JointAngles>(m, "JointAngles", "A pose of the rig: the pan and tilt servo angles (rad).")
      .def(py::init<>())
      .def(py::init([](double pan_rad, double tilt_rad) { return JointAngles{pan_rad, tilt_rad}; }), "pan_rad"_a,
           "tilt_rad"_a)
      .def_readwrite("pan_rad", &JointAngles::pan_rad)
      .def_readwrite("tilt_rad", &JointAngles::tilt_rad)
      .def("__repr__", [](const JointAngles& a) {
        return "JointAngles(pan_rad=" + io::shortest_decimal(a.pan_rad) + ", tilt_rad=" + io::shortest_decimal(a.tilt_rad) + ")";
      });

  py::class_<RotationAxis>(m, "RotationAxis",
                           "A rotation axis: a unit direction and the line's point nearest the origin (m), in the\n"
                           "world (the camera at rest). Turning by a positive angle is right-handed about the direction.")
      .def(py::init<>())
      .def(py::init<const Eigen::Vector3d&, const Eigen::Vector3d&>(), "direction"_a, "point"_a,
           "The axis along `direction` (normalised) through `point` (any point on the line, m).")
      .def_property_readonly("direction", &RotationAxis::direction, "The unit direction.")
      .def_property_readonly("point", &RotationAxis::point, "The line's point nearest the origin (m).")
      .def("rotation", &RotationAxis::rotation, "angle_rad"_a, "The 3x3 rotation by angle_rad about the direction.")
      .def("isometry", [](const RotationAxis& a, double angle) -> Eigen::Matrix4d { return a.isometry(angle).matrix(); },
           "angle_rad"_a, "The 4x4 transform T(p) R(n, angle) T(-p): the turn about this line.")
      .def("rotate", &RotationAxis::rotate, "x"_a, "angle_rad"_a, "The point x (m) turned about this line.")
      .def("reversed", &RotationAxis::reversed, "The same line with the opposite direction.")
      .def("__repr__", [](const RotationAxis& a) {
        return "RotationAxis(direction=" + vector_text(a.direction()) + ", point=" + vector_text(a.point()) + ")";
      });

  py::class_<ServoMap>(m, "ServoMap",
                       "A servo's pulse-to-angle map: rest pulse, gain, pulse limits and backlash, and the\n"
                       "calibrated bend where the servo's map is not a line (docs/calibration-file.md).")
      .def(py::init<>(), "A 1500 us centred servo of 0.09 deg/us over 500..2500 us.")
      .def(py::init<double, double, double, double, double>(), "rest_us"_a, "gain_rad_per_us"_a, "min_us"_a,
           "max_us"_a, "backlash_us"_a = 0.0, "Raises InputError when the values cannot describe a servo.")
      .def_property_readonly("rest_us", &ServoMap::rest_us)
      .def_property_readonly("gain_rad_per_us", &ServoMap::gain_rad_per_us)
      .def_property_readonly("min_us", &ServoMap::min_us)
      .def_property_readonly("max_us", &ServoMap::max_us)
      .def_property_readonly("backlash_us", &ServoMap::backlash_us)
      .def_property_readonly("min_rad", &ServoMap::min_rad, "The angle at min_us (rad).")
      .def_property_readonly("max_rad", &ServoMap::max_rad, "The angle at max_us (rad).")
      .def_property_readonly("calibrated_low_us", &ServoMap::calibrated_low_us,
                             "The lowest pulse the calibration saw (the map is extrapolated beyond).")
      .def_property_readonly("calibrated_high_us", &ServoMap::calibrated_high_us)
      .def_property_readonly("bend_coefficients_rad", [](const ServoMap& s) { return s.curve().coefficients_rad; },
                             "The curve's coefficients (rad) of degree 2, 3, ... in (pulse - rest) / scale; empty: a line.")
      .def_property_readonly("bend_scale_us", [](const ServoMap& s) { return s.curve().scale_us; })
      .def_property_readonly("beyond_slopes_rad_per_us", &ServoMap::beyond_slopes_rad_per_us,
                             "The slopes (rad/us) the map goes on with below and above its calibrated range.")
      .def("angle_rad", &ServoMap::angle_rad, "pulse_us"_a, "The angle (rad) a pulse (us) turns the servo to.")
      .def("pulse_us", &ServoMap::pulse_us, "angle_rad"_a, "The pulse (us) for an angle (rad), not quantised.")
      .def("quantised_pulse_us", &ServoMap::quantised_pulse_us, "angle_rad"_a,
           "The pulse for an angle in the board's 0.5 us steps.")
      .def("with_limits", &ServoMap::with_limits, "min_us"_a, "max_us"_a)
      .def("with_backlash", &ServoMap::with_backlash, "backlash_us"_a)
      .def("__repr__", [](const ServoMap& s) {
        return "ServoMap(rest_us=" + io::shortest_decimal(s.rest_us()) + ", gain_rad_per_us=" +
               io::shortest_decimal(s.gain_rad_per_us()) + ", min_us=" + io::shortest_decimal(s.min_us()) +
               ", max_us=" + io::shortest_decimal(s.max_us()) + ", backlash_us=" + io::shortest_decimal(s.backlash_us()) +
               ")";
      });
  m.def("quantise_pulse_us", &quantise_pulse_us, "pulse_us"_a, "A pulse rounded to the board's 0.5 us steps.");

  py::class_<PinholeCamera>(m, "PinholeCamera",
                            "The camera: image size (px), focal lengths and principal point (px), and OpenCV's\n"
                            "distortion k1, k2, p1, p2, k3.")
      .def(py::init<>())
      .def_readwrite("width", &PinholeCamera::width)
      .def_readwrite("height", &PinholeCamera::height)
      .def_readwrite("fx", &PinholeCamera::fx)
      .def_readwrite("fy", &PinholeCamera::fy)
      .def_readwrite("cx", &PinholeCamera::cx)
      .def_readwrite("cy", &PinholeCamera::cy)
      .def_readwrite("distortion", &PinholeCamera::distortion, "[k1, k2, p1, p2, k3] (OpenCV's order).")
      .def("project", &PinholeCamera::project, "point_camera_m"_a, "The pixel of a point in the camera frame.")
      .def("unproject", &PinholeCamera::unproject, "pixel"_a, "z_m"_a,
           "The camera-frame point at depth z_m (along the optical axis) seen at a pixel.")
      .def("ray", &PinholeCamera::ray, "pixel"_a, "The unit ray through a pixel, in the camera frame.")
      .def("resized", &PinholeCamera::resized, "factor"_a,
           "The same lens with its image scaled by factor (sizes rounded down, focal lengths and the\n"
           "principal point scaled, distortion unchanged).")
      .def("undistort_pixel", &PinholeCamera::undistort_pixel, "pixel"_a,
           "The normalised undistorted image point (x/z, y/z) of a pixel.")
      .def("check", [](const PinholeCamera& c) { return c.invariant_violation(); },
           "What makes this camera invalid; empty when it is valid.")
      .def("try_ray", &PinholeCamera::try_ray, "pixel"_a,
           "The unit ray through a pixel, or None where the distortion has no inverse there.")
      .def("__repr__", [](const PinholeCamera& c) { return camera_text(c); });

  py::class_<Checkerboard>(m, "Checkerboard", "The calibration board: inner corners and square size (m).")
      .def(py::init<>())
      .def(py::init([](int cols, int rows, double square_m) { return Checkerboard{cols, rows, square_m}; }), "cols"_a,
           "rows"_a, "square_m"_a)
      .def_readwrite("cols", &Checkerboard::cols)
      .def_readwrite("rows", &Checkerboard::rows)
      .def_readwrite("square_m", &Checkerboard::square_m)
      .def("__repr__", [](const Checkerboard& b) {
        return "Checkerboard(cols=" + std::to_string(b.cols) + ", rows=" + std::to_string(b.rows) +
               ", square_m=" + io::shortest_decimal(b.square_m) + ")";
      });

  py::class_<NominalRig>(m, "NominalRig", "What is known before calibration: camera, board, datasheet servos.")
      .def(py::init<>())
      .def_readwrite("camera", &NominalRig::camera)
      .def_readwrite("board", &NominalRig::board)
      .def_readwrite("pan_servo", &NominalRig::pan_servo)
      .def_readwrite("tilt_servo", &NominalRig::tilt_servo);

  py::class_<PanTiltModel>(m, "PanTiltModel",
                           "The calibrated rig: both rotation axes, both servo maps and the camera.\n"
                           "world_T_camera(pan, tilt) = A_pan(pan) A_tilt(tilt), A(q) = T(p) R(n, q) T(-p).")
      .def(py::init<>())
      .def(py::init([](const RotationAxis& pan_axis, const RotationAxis& tilt_axis, const ServoMap& pan_servo,
                       const ServoMap& tilt_servo, const PinholeCamera& camera) {
             return PanTiltModel{pan_axis, tilt_axis, pan_servo, tilt_servo, camera};
           }),
           "pan_axis"_a, "tilt_axis"_a, "pan_servo"_a, "tilt_servo"_a, "camera"_a)
      .def_readwrite("pan_axis", &PanTiltModel::pan_axis)
      .def_readwrite("tilt_axis", &PanTiltModel::tilt_axis)
      .def_readwrite("pan_servo", &PanTiltModel::pan_servo)
      .def_readwrite("tilt_servo", &PanTiltModel::tilt_servo)
      .def_readwrite("camera", &PanTiltModel::camera)
      .def("world_T_camera",
           [](const PanTiltModel& model, double pan, double tilt) -> Eigen::Matrix4d {
             return model.world_T_camera(pan, tilt).matrix();
           },
           "pan_rad"_a, "tilt_rad"_a, "The camera's pose in the world at these servo angles, a 4x4 array.")
      .def("world_from_camera", &PanTiltModel::world_from_camera, "point_camera_m"_a, "pan_rad"_a, "tilt_rad"_a)
      .def("camera_from_world", &PanTiltModel::camera_from_world, "point_world_m"_a, "pan_rad"_a, "tilt_rad"_a)
      .def("angles_from_pulses", &PanTiltModel::angles_from_pulses, "pan_us"_a, "tilt_us"_a,
           "The servo angles the pulses give, through the maps.")
      .def("__repr__", [](const PanTiltModel& model) {
        // The axes, the servos' rest and gain, the camera: what tells two rigs apart.
        const auto servo = [](const ServoMap& s) {
          return "ServoMap(rest_us=" + io::shortest_decimal(s.rest_us()) + ", gain_rad_per_us=" +
                 io::shortest_decimal(s.gain_rad_per_us()) + ", ...)";
        };
        return "PanTiltModel(pan_axis=RotationAxis(direction=" + vector_text(model.pan_axis.direction()) + ", point=" +
               vector_text(model.pan_axis.point()) + "), tilt_axis=RotationAxis(direction=" +
               vector_text(model.tilt_axis.direction()) + ", point=" + vector_text(model.tilt_axis.point()) +
               "), pan_servo=" + servo(model.pan_servo) + ", tilt_servo=" + servo(model.tilt_servo) +
               ", camera=" + camera_text(model.camera) + ")";
      });

  py::class_<SweepBends>(m, "SweepBends",
                         "What a sweep's moves tell of their servo's bend, whatever map was chosen: the terms of\n"
                         "degree 2 (a bow) and 3 (an S) of a map with both, at the farthest move from rest, with\n"
                         "their 1-sigma (rad); all 0 when not measured.")
      .def(py::init<>())
      .def_readwrite("bow_rad", &SweepBends::bow_rad)
      .def_readwrite("bow_sigma_rad", &SweepBends::bow_sigma_rad)
      .def_readwrite("s_bend_rad", &SweepBends::s_bend_rad)
      .def_readwrite("s_bend_sigma_rad", &SweepBends::s_bend_sigma_rad);
  py::class_<JointSigma>(m, "JointSigma", "1-sigma uncertainties of one joint, as a calibration gives them.")
      .def(py::init<>())
      .def_readwrite("direction_rad", &JointSigma::direction_rad, "Of the axis direction (an angle).")
      .def_readwrite("point_m", &JointSigma::point_m, "Of the axis point, across the axis.")
      .def_readwrite("gain_rel", &JointSigma::gain_rel, "Of the gain, relative.")
      .def_readwrite("bend_rad", &JointSigma::bend_rad, "Of a bending map's largest departure over the calibrated range.")
      .def_readwrite("settle_rad", &JointSigma::settle_rad, "The servo's own scatter about its map, move to move.")
      .def_readwrite("sweep", &JointSigma::sweep, "What the sweep's moves tell of the bend beyond them.");
  py::class_<CameraSigma>(m, "CameraSigma", "1-sigma uncertainties of the camera's intrinsics (0 when given).")
      .def(py::init<>())
      .def_readwrite("focal_px", &CameraSigma::focal_px)
      .def_readwrite("principal_px", &CameraSigma::principal_px)
      .def_readwrite("covariance", &CameraSigma::covariance,
                     "The intrinsics' 9 x 9 covariance (fx, fy, cx, cy, k1, k2, p1, p2, k3), or None: with it each\n"
                     "pixel's ray takes the projection uncertainty there.");
  py::class_<ModelUncertainty>(m, "ModelUncertainty",
                               "A calibration's uncertainties, from which aim() predicts its error\n"
                               "(model_uncertainty(read_calibration(path)) reads them).")
      .def(py::init<>())
      .def_readwrite("pan", &ModelUncertainty::pan)
      .def_readwrite("tilt", &ModelUncertainty::tilt)
      .def_readwrite("camera", &ModelUncertainty::camera);
  py::class_<PointingError>(m, "PointingError", "An aim's predicted 1-sigma pointing error at the target.")
      .def_readonly("sigma_mm", &PointingError::sigma_mm, "Across the line of sight at the target (mm).")
      .def_readonly("sigma_px", &PointingError::sigma_px, "In the image, at the chosen pixel (px).")
      .def("__repr__", [](const PointingError& e) {
        return "PointingError(sigma_mm=" + io::shortest_decimal(e.sigma_mm) + ", sigma_px=" + io::shortest_decimal(e.sigma_px) + ")";
      });

  py::class_<AimResult>(m, "AimResult", "What aim() found; `status` is 'ok' or why not, `message` says more.")
      .def_property_readonly("status", [](const AimResult& r) { return std::string(to_string(r.status)); },
                             "'ok', 'unreachable', 'out_of_limits' or 'no_convergence'.")
      .def_readonly("pan_rad", &AimResult::pan_rad)
      .def_readonly("tilt_rad", &AimResult::tilt_rad)
      .def_readonly("pan_us", &AimResult::pan_us, "The pulse for pan_rad, landing from below (not quantised).")
      .def_readonly("tilt_us", &AimResult::tilt_us)
      .def_readonly("range_m", &AimResult::range_m, "The distance from the optical centre to the target along the ray.")
      .def_readonly("residual_m", &AimResult::residual_m, "How far the model's ray misses the target.")
      .def_readonly("iterations", &AimResult::iterations)
      .def_readonly("message", &AimResult::message, "Why, when status is not 'ok'.")
      .def_readonly("warning", &AimResult::warning, "With 'ok': a pulse beyond what the calibration saw.")
      .def_readonly("predicted_error", &AimResult::predicted_error,
                    "With 'ok' and an uncertainty: the predicted 1-sigma PointingError, else None.")
      .def("__repr__", [](const AimResult& r) {
        return std::string("AimResult(status='") + to_string(r.status) + "', pan_us=" + io::shortest_decimal(r.pan_us) +
               ", tilt_us=" + io::shortest_decimal(r.tilt_us) + ")";
      });

  m.def(
      "aim",
      [](const PanTiltModel& model, const py::object& target_m, const py::object& pixel, const std::string& solver,
         const py::object& from, double tolerance_m, int max_iterations, const std::optional<ModelUncertainty>& uncertainty) {
        const Eigen::Vector3d target = numbers_argument<3>(target_m, "target_m", "x, y, z in metres, world frame");
        std::optional<Eigen::Vector2d> at;
        if (!pixel.is_none()) at = numbers_argument<2>(pixel, "pixel", "u, v in pixels");
        AimOptions options = aim_options(at, solver, from, tolerance_m, max_iterations);
        options.uncertainty = uncertainty;
        return aim(model, target, options);
      },
      "model"_a, "target_m"_a, "pixel"_a = py::none(), "solver"_a = "newton", "from_"_a = py::none(),
      "tolerance_m"_a = AimOptions{}.tolerance_m, "max_iterations"_a = AimOptions{}.max_iterations,
      "uncertainty"_a = py::none(),
      "The servo angles and pulses that put target_m (world, m) on `pixel` (default: the principal\n"
      "point, the optical axis).\n\n"
      "solver: 'newton' (default), 'jacobian-transpose' (the paper's Algorithm 1) or 'ideal' (axes\n"
      "through the optical centre). from_: the current pose, a JointAngles or (pan_rad, tilt_rad);\n"
      "of several solutions the nearest is chosen. uncertainty: a ModelUncertainty, so that the\n"
      "result predicts its error (predicted_error). Returns an AimResult; a target that cannot be\n"
      "reached is a status, not an exception (docs/aiming.md).");

  py::class_<TrackResult>(m, "TrackResult", "track(): the world point seen, and the aim at it.")
      .def_readonly("target_world_m", &TrackResult::target_world_m)
      .def_readonly("aim", &TrackResult::aim);
  m.def(
      "track",
      [](const PanTiltModel& model, const py::object& current, const py::object& pixel, double z_m,
         const py::object& aim_pixel, const std::string& solver) {
        std::optional<Eigen::Vector2d> at;
        if (!aim_pixel.is_none()) at = numbers_argument<2>(aim_pixel, "aim_pixel", "u, v in pixels");
        AimOptions options = aim_options(at, solver, py::none(), AimOptions{}.tolerance_m, AimOptions{}.max_iterations);
        return track(model, joint_angles(current, "current"), numbers_argument<2>(pixel, "pixel", "u, v in pixels"), z_m,
                     options);
      },
      "model"_a, "current"_a, "pixel"_a, "z_m"_a, "aim_pixel"_a = py::none(), "solver"_a = "newton",
      "A point seen at `pixel` with depth z_m while the rig stands at `current` (JointAngles or\n"
      "(pan_rad, tilt_rad)): the world point, and the aim that puts it on aim_pixel.");
}

}  // namespace pantilt::python
