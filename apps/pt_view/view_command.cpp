// pt_view: click to aim (the window and its loop: pantilt/view/view.hpp). This file opens the
// calibration, the camera and the board the command line names, and reports on stdout.
#include "pt_view/view_command.hpp"

#include <ostream>

#include "common/live_rig.hpp"
#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/view/view.hpp"

namespace pantilt::apps {

int run_view(const ViewCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.calibration.empty() || command.device.empty() || command.camera.empty()) {
      throw InputError("--calib, --device and --camera are needed");
    }
    if (!(command.jog_us > 0.0)) throw InputError("--jog must be positive");
    view::ViewOptions options;
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      options.pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    options.range_m = command.range_m;
    options.correct = command.correct;
    options.jog_us = command.jog_us;
    options.settle_s = command.settle_s;
    options.save_dir = command.save_dir;
    options.frames = command.frames;
    options.log = [&](const std::string& line) { out << line << std::endl; };
    options.warn = [&](const std::string& line) { err << "pt_view: " << line << std::endl; };
    const io::Calibration calibration = io::read_calibration(command.calibration);
    LiveRigOptions live_options;
    live_options.camera = command.camera;
    live_options.rig = command.rig;
    live_options.device = command.device;
    live_options.sim_widths = command.sim_widths;
    live_options.banner_timeout_s = command.banner_timeout_s;
    LiveRig live = open_camera_and_rig(live_options);
    const std::unique_ptr<device::ServoLink> link = open_board(live_options);
    view::run_view(*link, *live.opened.camera, calibration.model, live.rig, options);
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_view: " << e.what() << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    err << "pt_view: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
