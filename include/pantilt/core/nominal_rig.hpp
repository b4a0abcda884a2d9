/// @file nominal_rig.hpp
/// What the rig's user knows of it before calibration: the camera's intrinsics, the board,
/// and each servo's nominal map (its rest pulse, which defines the world frame, and the
/// datasheet gain, over the pulse limits). rig.yaml holds it (io/dataset.hpp), the calibrator
/// starts from it (calib/calibrate.hpp), the synthetic rig's user believes it (sim).
#pragma once

#include "pantilt/core/checkerboard.hpp"
#include "pantilt/core/pinhole_camera.hpp"
#include "pantilt/core/servo_map.hpp"

namespace pantilt {

struct NominalRig {
  PinholeCamera camera;
  Checkerboard board;
  ServoMap pan_servo;
  ServoMap tilt_servo;
};

}  // namespace pantilt
