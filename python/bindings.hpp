// The Python module `pantilt` (pybind11), one translation unit per part of the library so
// each compiles alone (pybind11 costs ~10 s a file): module.cpp makes the module and its
// exceptions and calls these.
#pragma once

#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "pantilt/device/servo_link.hpp"

namespace pantilt::python {

void bind_core(pybind11::module_& m);    ///< core.cpp: the model, aim(), track()
void bind_io(pybind11::module_& m);      ///< io.cpp: calibration files, datasets, camera files, URDF
void bind_calib(pybind11::module_& m);   ///< calib.cpp: calibrate_dataset() and its result
void bind_device(pybind11::module_& m);  ///< device.cpp: the serial link to the board
void bind_sim(pybind11::module_& m);     ///< sim.cpp: the synthetic rigs and their datasets
void bind_capture(pybind11::module_& m);  ///< capture.cpp: cameras and boards of Python's own, live work

/// Python's ServoLink: the serial link (a unique_ptr) held so that close() releases the port
/// early; a closed link refuses further calls.
struct SerialLinkHolder {
  std::unique_ptr<device::ServoLink> link;
  device::ServoLink& get() {
    if (!link) throw device::DeviceError("the serial link is closed");
    return *link;
  }
};

/// Points as the rows of one array (N x 2 or N x 3, numpy with pybind11/eigen.h), not a list
/// of small arrays.
template <int N>
Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor> rows(const std::vector<Eigen::Matrix<double, N, 1>>& points) {
  Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor> out(Eigen::Index(points.size()), N);
  for (std::size_t i = 0; i < points.size(); ++i) out.row(Eigen::Index(i)) = points[i].transpose();
  return out;
}

}  // namespace pantilt::python
