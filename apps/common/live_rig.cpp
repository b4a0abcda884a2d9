// open_camera_and_rig / open_board (live_rig.hpp).
#include "common/live_rig.hpp"

#include "pantilt/core/error.hpp"
#include "pantilt/io/camera_file.hpp"

namespace pantilt::apps {

LiveRig open_camera_and_rig(const LiveRigOptions& options) {
  std::optional<io::DatasetRig> rig;
  if (!options.rig.empty()) rig = io::read_rig(options.rig);
  capture::CameraOptions camera_options;
  camera_options.widths_file = !options.sim_widths.empty() ? options.sim_widths : options.device + ".widths";
  if (rig) {
    camera_options.width = rig->camera.width;
    camera_options.height = rig->camera.height;
  }
  LiveRig live{capture::open_camera(options.camera, camera_options), {}};
  if (!rig) rig = live.opened.rig;
  if (!rig) {
    throw InputError("--camera " + options.camera +
                     ": a real camera needs --rig rig.yaml: its image size (and its intrinsics when known), the board "
                     "and the servos; templates for common hardware are in examples/rigs/ (docs/dataset-format.md)");
  }
  if (!options.camera_file.empty()) rig->camera = io::read_camera_file(options.camera_file);
  live.rig = *rig;
  return live;
}

std::unique_ptr<device::ServoLink> open_board(const LiveRigOptions& options) {
  device::SerialOptions serial;
  serial.banner_timeout_s = options.banner_timeout_s;
  return device::open_serial_link(options.device, serial);
}

}  // namespace pantilt::apps
