// pt_calibrate --device: the live session. Opens the camera and the board, runs the sweep
// (pantilt::capture) into --save-dataset, printing each frame; run_calibrate then calibrates
// that dataset as any other.
#include <iostream>
#include <ostream>

#include "common/live_rig.hpp"
#include "common/parse.hpp"
#include "pantilt/capture/session.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pt_calibrate/calibrate_command.hpp"

namespace pantilt::apps {
namespace {

std::optional<std::pair<double, double>> range_from(const std::string& text, const std::string& option) {
  if (text == "auto") return std::nullopt;
  const std::vector<double> range = parse_numbers(text, 2, option);
  return std::pair{range[0], range[1]};
}

}  // namespace

void run_live_session(const CalibrateCommand& command, std::ostream& /*out*/, std::ostream& err) {
  // The session's progress and prompts go to stderr, always: stdout holds the summary only.
  std::ostream& out = err;
  capture::SessionOptions options;
  options.pan_range_us = range_from(command.pan_range, "--pan-range");
  options.tilt_range_us = range_from(command.tilt_range, "--tilt-range");
  options.pan_frames = command.pan_frames;
  options.tilt_frames = command.tilt_frames;
  options.mixed.frames = command.mixed_frames;
  options.stations = command.stations;
  options.placements = command.placements;
  options.place_board = [&command, &out](int station, const std::string& instruction) {
    out << "pt_calibrate: " << instruction << std::endl;
    if (command.yes) return;
    out << "pt_calibrate: press Enter when the board is at station " << station << std::endl;
    std::string answer;
    if (!std::getline(std::cin, answer)) {
      if (interrupted) throw Cancelled("the session was stopped at the prompt for board station " + std::to_string(station));
      throw InputError("no answer on the terminal for board station " + std::to_string(station) +
                       " (standard input closed); give --yes when nobody is there to move the board");
    }
  };
  options.settle_s = command.settle_s;
  options.log = [&out](const std::string& line) { out << "pt_calibrate: " << line << std::endl; };
  if (command.overwrite && command.resume) throw InputError("--overwrite and --resume exclude each other");
  options.existing = command.overwrite ? capture::ExistingDataset::overwrite
                     : command.resume  ? capture::ExistingDataset::resume
                                       : capture::ExistingDataset::refuse;
  options.cancelled = [] { return interrupted.load(); };

  // Everything that can be refused is refused before the camera and the board are opened
  // (opening the port resets the board).
  capture::check_session(command.save_dataset, options);
  LiveRigOptions live_options;
  live_options.camera = command.camera;
  live_options.rig = command.rig;
  live_options.device = command.device;
  live_options.sim_widths = command.sim_widths;
  live_options.camera_file = command.choices.camera_file;  // given intrinsics go into the session's rig.yaml
  live_options.banner_timeout_s = command.banner_timeout_s;
  LiveRig live = open_camera_and_rig(live_options);
  capture::OpenedCamera& opened = live.opened;
  io::DatasetRig* rig = &live.rig;
  if (!rig->intrinsics_given && command.placements < int(standard_placements().size())) {
    // One board distance cannot tell the focal length from the distance (docs/calibration.md).
    out << "pt_calibrate: note: the camera will be estimated from the sweep; --placements "
        << standard_placements().size()
        << " (the board nearer, then turned either way) tells its focal length from the board's distance, "
           "without them the axes come out about 3x less accurate along the optical axis"
        << std::endl;
  }
  const std::unique_ptr<device::ServoLink> link = open_board(live_options);
  out << "pt_calibrate: live session: " << link->firmware() << " on " << command.device << ", camera "
      << opened.camera->description() << ", dataset " << command.save_dataset << std::endl;
  capture::SessionResult result;
  const std::string so_far = "; the frames captured before are in " + command.save_dataset;
  try {
    result = capture::run_session(*link, *opened.camera, *rig, command.save_dataset, options);
  } catch (const Cancelled&) {
    throw;  // says what the dataset keeps
  } catch (const device::DeviceError& e) {
    // The board stopped mid-sweep: say what is already on disk (a dataset of the frames so far).
    throw device::DeviceError(std::string(e.what()) + so_far);
  } catch (const std::exception& e) {
    // Something else stopped the sweep (the camera, or the sim camera no longer seeing pulse
    // widths because the board is gone): a board that no longer answers is the cause (exit 4).
    try {
      link->status();
    } catch (const device::DeviceError& gone) {
      throw device::DeviceError(std::string(gone.what()) + " (the sweep stopped: " + e.what() + ")" + so_far);
    }
    if (dynamic_cast<const InputError*>(&e) != nullptr) throw InputError(std::string(e.what()) + so_far);
    throw Error(std::string(e.what()) + so_far);
  }
  out << "pt_calibrate: captured " << result.frames - result.kept << " frames"
      << (result.kept > 0 ? " and kept " + std::to_string(result.kept) + " from the interrupted session" : "")
      << ", the board seen in " << result.frames_with_board << "; calibrating " << command.save_dataset << std::endl;
}

}  // namespace pantilt::apps
