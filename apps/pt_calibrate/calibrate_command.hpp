// pt_calibrate's work, apart from its command line: read the dataset, calibrate, write.
#pragma once

#include <atomic>

#include <iosfwd>
#include <string>

#include "pantilt/io/urdf.hpp"
#include "pantilt/pipeline/calibrate_dataset.hpp"

namespace pantilt::apps {

struct CalibrateCommand {
  std::string dataset;
  std::string calibration;  ///< --calib: export --urdf / --export-camera from this file, no calibration
  std::string out;
  bool detect_only = false;  ///< find the board and write --save-corners, no calibration
  pipeline::DatasetChoices choices;  ///< --method, --intrinsics, --noise and the other fit options
  std::string report;  ///< optional: the summary also written here
  std::string report_dir;  ///< optional: report.png and report.txt written here
  std::string urdf;        ///< optional: the calibrated rig as URDF
  io::UrdfOptions urdf_options;  ///< its names' prefix, effort and velocity limits
  std::string export_camera;  ///< optional: the camera used, in OpenCV's FileStorage YAML
  std::string save_corners;    ///< optional: the corners found in the images written here (corners.csv format)

  // A live session (--device): the rig sweeps itself, the frames go to save_dataset, and that
  // dataset is calibrated (live_session.cpp).
  std::string device;          ///< the board's serial port
  std::string camera;          ///< sim:PRESET[:SEED], openni2[:URI], a device index, a path or URL
  std::string rig;             ///< rig.yaml describing camera, board and servos (sim cameras know theirs)
  std::string save_dataset;    ///< the dataset directory the session writes
  bool overwrite = false;      ///< replace the dataset in save_dataset
  bool resume = false;         ///< continue the interrupted session that wrote save_dataset
  std::string pan_range = "auto";   ///< "MIN_US,MAX_US" or auto (from the rest frame)
  std::string tilt_range = "auto";
  int pan_frames = 25;
  int tilt_frames = 11;
  int mixed_frames = 8;
  int stations = 1;            ///< board placements; each further one asked for on the terminal
  int placements = 0;          ///< nearer and turned placements after them (capture::SessionOptions)
  bool yes = false;            ///< do not wait for Enter when asking for a board station
  double settle_s = 0.5;
  std::string sim_widths;      ///< sim camera: pt_fwsim's widths file (default DEVICE.widths)
  double banner_timeout_s = 3.0;
};

/// Runs the live session of `command` into command.save_dataset (see capture/session.hpp).
/// Throws InputError, FileError or device::DeviceError.
void run_live_session(const CalibrateCommand& command, std::ostream& out, std::ostream& err);

/// Set by pt_calibrate's SIGINT handler (Ctrl-C): the session stops before its next move and
/// the fit within an iteration, saying what was kept.
extern std::atomic<bool> interrupted;

/// Returns the exit code: 0 written; 2 bad input or a failed fit (nothing is written); 4 the
/// board failed during a live session; 130 interrupted (Ctrl-C).
int run_calibrate(const CalibrateCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
