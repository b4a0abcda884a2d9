// `import pantilt`: the module, its exceptions (pantilt::Error and its kinds as Python
// exceptions carrying the library's message) and its parts (bindings.hpp).
#include <pybind11/eval.h>
#include <pybind11/pybind11.h>

#include <string>

#include "bindings.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"
#include "pantilt/version.hpp"

namespace py = pybind11;

PYBIND11_MODULE(pantilt, m) {
  // Vectors cross as numpy arrays: without numpy the first call that passes one would fail, far
  // from the cause. Checked here, naming the interpreter that lacks it.
  try {
    py::module_::import("numpy");
  } catch (py::error_already_set& e) {
    const std::string python = py::str(py::module_::import("sys").attr("executable"));
    throw py::import_error("pantilt needs numpy, which " + python +
                           " cannot import (Debian: apt install python3-numpy and use /usr/bin/python3; elsewhere: "
                           "python3 -m pip install numpy): " + std::string(e.what()));
  }
  m.doc() =
      "pantilt: calibrate and aim home-built pan-tilt camera rigs.\n\n"
      "Units are SI (metres, radians), pulses in microseconds; frames are OpenCV's (x right, y down,\n"
      "z forward) and the world is the camera at rest. Vectors and matrices are numpy arrays.\n\n"
      "  rig = pantilt.read_calibration('calib.yaml').model\n"
      "  result = pantilt.aim(rig, [0.4, -0.3, 2.0])\n"
      "  if result.status == 'ok': print(result.pan_us, result.tilt_us)\n\n"
      "Errors are pantilt.Error (a RuntimeError) or one of its kinds: InputError (bad input, also a\n"
      "ValueError), FileError (a file that cannot be read or written, also an OSError) and\n"
      "DeviceError (the board), StrictError (strict=True and a warning).";
  m.attr("__version__") = pantilt::kVersion;
  static py::exception<pantilt::Error> error(m, "Error", PyExc_RuntimeError);
  error.doc() = "pantilt's errors; the message says what and where (file, line, field).";
  // The kinds derive from Error and from the Python exception a caller would expect.
  const py::object base = error;
  const auto kind = [&](const char* name, PyObject* also, const char* doc) {
    const py::tuple bases = also != nullptr ? py::make_tuple(base, py::handle(also)) : py::make_tuple(base);
    py::object type = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc((std::string("pantilt.") + name).c_str(), doc, bases.ptr(), nullptr));
    m.attr(name) = type;
    return type;
  };
  static py::object input_error = kind("InputError", PyExc_ValueError, "Bad input: a value, option or file content.");
  static py::object file_error = kind("FileError", PyExc_OSError, "A file that cannot be read or written.");
  static py::object device_error = kind("DeviceError", nullptr, "The board failed or did not answer.");
  static py::object strict_error =
      kind("StrictError", nullptr, "A calibration with strict=True gave warnings: the message lists them.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const pantilt::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const pantilt::FileError& e) {
      PyErr_SetString(file_error.ptr(), e.what());
    } catch (const pantilt::device::DeviceError& e) {
      PyErr_SetString(device_error.ptr(), e.what());
    } catch (const pantilt::pipeline::StrictError& e) {
      PyErr_SetString(strict_error.ptr(), e.what());
    } catch (const pantilt::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  pantilt::python::bind_core(m);
  pantilt::python::bind_io(m);
  pantilt::python::bind_calib(m);
  pantilt::python::bind_device(m);
  pantilt::python::bind_sim(m);
  pantilt::python::bind_capture(m);
  // Every class without a repr of its own shows its values: numbers, strings and None as they
  // are, arrays by their shape, lists by their length ("FrameResidual(frame=3, rms_mm=0.41,
  // corner_mm=[54 items], ...)"), not "<pantilt.FrameResidual object at 0x...>".
  py::dict scope;
  scope["module"] = m;
  py::exec(R"py(
def _values_repr(self):
    cls = type(self)
    parts = []
    for name in sorted(dir(cls)):
        if name.startswith("_") or not isinstance(getattr(cls, name, None), property):
            continue
        try:
            value = getattr(self, name)
        except Exception:
            continue
        if value is None or isinstance(value, (bool, int, float, str)):
            parts.append(f"{name}={value!r}")
        elif hasattr(value, "shape"):
            parts.append(f"{name}=array{tuple(value.shape)}")
        elif isinstance(value, (list, tuple)):
            parts.append(f"{name}=[{len(value)} items]")
        else:
            parts.append(f"{name}={type(value).__name__}(...)")
    return f"{cls.__name__}({', '.join(parts)})"

for _name in dir(module):
    _cls = getattr(module, _name)
    if isinstance(_cls, type) and not issubclass(_cls, BaseException) and "__repr__" not in vars(_cls):
        _cls.__repr__ = _values_repr
)py", scope);
}
