/// @file dataset_input.hpp
/// The calibrator's input from a dataset on disk (io/dataset.hpp): its board and camera, the
/// nominal servo maps (rig.yaml's rest pulses and gains over the hobby range 500..2500 us; the
/// limits are the user's to narrow), and its frames in capture order with the 3D corners
/// given, each with its own covariance when `covariances` is not empty. Frames without corners
/// are left out. Header-only: needs the headers of pantilt::io and pantilt::calib.
#pragma once

#include <algorithm>
#include <map>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::calib {

inline Input input_from_dataset(const io::Dataset& dataset, const std::vector<io::DatasetCorner>& corners,
                                const std::vector<Eigen::Matrix3d>& covariances, const NoiseModel& noise) {
  const io::DatasetRig& rig = dataset.rig;
  Input input;
  input.board_cols = rig.board.cols;
  input.board_rows = rig.board.rows;
  input.square_m = rig.board.square_m;
  const auto nominal = [](double rest_us, double gain) { return ServoMapd(rest_us, gain, 500.0, 2500.0); };
  input.pan_nominal = nominal(rig.servo.pan_rest_us, rig.servo.pan_gain_rad_per_us);
  input.tilt_nominal = nominal(rig.servo.tilt_rest_us, rig.servo.tilt_gain_rad_per_us);
  input.camera = rig.camera;
  input.noise = noise;
  input.noise.fx_px = rig.camera.fx;
  std::map<int, std::size_t> index_of_frame;
  for (const io::DatasetFrame& f : dataset.frames) {
    index_of_frame[f.frame] = input.frames.size();
    input.frames.push_back({f.frame, f.pan_us, f.tilt_us, {}});
  }
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const io::DatasetCorner& c = corners[i];
    input.frames[index_of_frame.at(c.frame)].corners.push_back(
        {c.row, c.col, c.camera_m, covariances.empty() ? Eigen::Matrix3d::Zero().eval() : covariances[i]});
  }
  input.frames.erase(std::remove_if(input.frames.begin(), input.frames.end(),
                                    [](const Frame& f) { return f.corners.empty(); }),
                     input.frames.end());
  return input;
}

}  // namespace pantilt::calib
