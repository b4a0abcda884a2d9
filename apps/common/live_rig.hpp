// The live tools' hardware (pt_calibrate --device, pt_check): the camera a --camera source
// opens, the rig it is described by (--rig, or what a sim camera knows), and the board on
// --device, opened in that order (opening the port resets the board, so it comes last).
#pragma once

#include <memory>
#include <string>

#include "pantilt/capture/camera.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::apps {

struct LiveRigOptions {
  std::string camera;       ///< --camera SOURCE
  std::string rig;          ///< --rig rig.yaml; empty: the camera's own (sim) or an error
  std::string device;       ///< --device PORT
  std::string sim_widths;   ///< --sim-widths FILE; empty: DEVICE.widths
  std::string camera_file;  ///< --camera-file: the intrinsics that replace the rig's; empty: none
  double banner_timeout_s = 3.0;
};

struct LiveRig {
  capture::OpenedCamera opened;
  io::DatasetRig rig;
};

/// Opens the camera and reads the rig; throws InputError (a real camera without --rig, a
/// source that cannot be opened).
LiveRig open_camera_and_rig(const LiveRigOptions& options);

/// Opens the board; throws device::DeviceError.
std::unique_ptr<device::ServoLink> open_board(const LiveRigOptions& options);

}  // namespace pantilt::apps
