/// @file dataset_input.hpp
/// The calibrator's input from a dataset on disk (io/dataset.hpp): its board and camera, the
/// nominal servo maps (rig.yaml's rest pulses and gains over the hobby range 500..2500 us; the
/// limits are the user's to narrow), and its frames in capture order with the 3D corners
/// given, each with its own covariance when `covariances` is not empty. Frames without corners
/// are left out, but not their servo moves: a kept frame whose servo moved at a left-out one
/// says where it arrived from (Frame::pan_from_us, tilt_from_us), for the backlash.
/// Header-only: needs the headers of pantilt::io and pantilt::calib.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::calib {

inline Input input_from_dataset(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners,
                                const std::vector<Eigen::Matrix3d>& covariances, const NoiseModel& noise) {
  const io::DatasetRig& rig = dataset.rig;
  Input input;
  input.rig = rig;
  input.noise = noise;
  input.noise.fx_px = rig.camera.fx;
  std::map<int, std::size_t> index_of_frame;
  std::vector<Frame> all;
  for (const io::DatasetFrame& f : dataset.frames) {
    index_of_frame[f.frame] = all.size();
    Frame frame;
    frame.frame = f.frame;
    frame.pan_us = f.pan_us;
    frame.tilt_us = f.tilt_us;
    all.push_back(frame);
  }
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const io::DatasetCorner& c = corners[i];
    all[index_of_frame.at(c.frame)].corners.push_back(
        {c.row, c.col, c.camera_m, covariances.empty() ? Eigen::Matrix3d::Zero().eval() : covariances[i]});
  }
  // Per servo: where its current run of equal pulses began (-1: at power-on, at rest) and the
  // pulse before that run. A kept frame whose run began after a left-out frame gets that pulse.
  struct Run {
    double commanded_us;
    std::ptrdiff_t start = -1;
    double from_us = 0.0;
  };
  Run pan_run{rig.pan_servo.rest_us()};
  Run tilt_run{rig.tilt_servo.rest_us()};
  std::ptrdiff_t last_kept = -1;
  for (std::size_t k = 0; k < all.size(); ++k) {
    Frame& f = all[k];
    const auto follow = [&](Run& run, double pulse_us, std::optional<double>& from_us) {
      if (pulse_us != run.commanded_us) run = {pulse_us, std::ptrdiff_t(k), run.commanded_us};
      if (run.start - 1 > last_kept) from_us = run.from_us;
    };
    follow(pan_run, f.pan_us, f.pan_from_us);
    follow(tilt_run, f.tilt_us, f.tilt_from_us);
    if (f.corners.empty()) continue;
    last_kept = std::ptrdiff_t(k);
    input.frames.push_back(std::move(f));
  }
  return input;
}

}  // namespace pantilt::calib
