// The Python module `pantilt` (pybind11), one translation unit per part of the library so
// each compiles alone (pybind11 costs ~10 s a file): module.cpp makes the module and its
// exceptions and calls these.
#pragma once

#include <pybind11/pybind11.h>

namespace pantilt::python {

void bind_core(pybind11::module_& m);    ///< core.cpp: the model, aim(), track()
void bind_io(pybind11::module_& m);      ///< io.cpp: calibration files, datasets, camera files, URDF
void bind_calib(pybind11::module_& m);   ///< calib.cpp: calibrate_dataset() and its result
void bind_device(pybind11::module_& m);  ///< device.cpp: the serial link to the board
void bind_sim(pybind11::module_& m);     ///< sim.cpp: the synthetic rigs and their datasets

}  // namespace pantilt::python
