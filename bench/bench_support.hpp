// What the benchmarks share: timing a piece of work by its median over repeats, the median of
// values, an RMS accumulator, and both axes' errors against the truth.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <vector>

#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::bench {

/// The median of `values` (the element at n / 2 once sorted; values taken by copy).
inline double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

/// The median wall time of `work` over `repeats` runs, ms.
inline double median_ms(int repeats, const std::function<void()>& work) {
  std::vector<double> times;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    work();
    times.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  return median(times);
}

/// The root mean square of the values added.
struct Rms {
  double sum = 0.0;
  int n = 0;
  void add(double x) {
    sum += x * x;
    ++n;
  }
  double value() const { return n > 0 ? std::sqrt(sum / n) : 0.0; }
};

/// Both axes' errors over the estimates added: direction (deg), the point across the optical
/// axis (x, y) and along it (z), mm.
struct AxisErrors {
  Rms direction, lateral, along_z;
  void add(const PanTiltModel& estimate, const PanTiltModel& truth) {
    for (const auto& [a, t] : {std::pair{&estimate.pan_axis, &truth.pan_axis}, std::pair{&estimate.tilt_axis, &truth.tilt_axis}}) {
      direction.add(rad_to_deg(direction_difference_rad(*a, *t)));
      const Eigen::Vector3d miss_mm = (a->point() - t->point()) * 1e3;
      lateral.add(miss_mm.head<2>().norm());
      along_z.add(miss_mm.z());
    }
  }
  double point() const { return std::sqrt(lateral.value() * lateral.value() + along_z.value() * along_z.value()); }
};

}  // namespace pantilt::bench
