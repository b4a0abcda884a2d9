// pt_track's work, apart from its command line: keep a target on a chosen pixel with a
// calibrated rig (capture/tracking.hpp), on the board and camera named, or on the synthetic rig
// with a simulated clock (--sim); a per-frame log, a plot of the pixel error, the latency tool.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

namespace pantilt::apps {

struct TrackCommand {
  std::string calibration;   ///< --calib
  std::string device;        ///< --device PORT (a board), or empty with --sim
  std::string camera;        ///< --camera SOURCE: simtarget:PRESET[:SEED] (beside pt_fwsim), or a VideoCapture/openni2 source
  std::string sim;           ///< --sim PRESET[:SEED]: the synthetic rig, a simulated board and clock, no hardware
  std::string sim_widths;    ///< simtarget: pt_fwsim's widths file (default DEVICE.widths)
  std::string motion = "random";  ///< sim targets: the target's path (capture::target_motion)
  std::string target = "blob";    ///< blob, aruco[:ID], face or json (the user's detector on stdin)
  std::string cascade;            ///< face: the Haar cascade (default: opencv-data's frontal face)
  double face_width_m = 0.15;     ///< face: its width, for its range
  std::string dictionary = "4X4_50";  ///< aruco targets
  std::string blob_low = "0,0,150";     ///< B,G,R
  std::string blob_high = "90,90,255";  ///< B,G,R
  double diameter_m = 0.10;  ///< the blob's diameter or the marker's side, for its range
  std::string controller = "pantilt";  ///< pantilt, pid, or (with --sim) both
  std::string pid = "0.15,0.75,0.005";  ///< KP,KI,KD (us per px, per px s, s per px): bench_tracking's grid at half size, halved for full-size px
  std::string pixel;         ///< "U,V"; empty: the principal point
  double seconds = 10.0;
  double slew_us_per_s = 4400.0;
  double command_latency_s = 0.02;
  double camera_latency_s = 0.05;  ///< unstamped frames, and the sim camera's
  double latency_sigma_s = 0.0;    ///< how much the latencies vary (1 sigma)
  double exposure_s = 0.0;         ///< each frame's exposure (the tracker's, and the sim camera's)
  double dead_zone_us = 2.0;
  double fps = 30.0;               ///< sim cameras
  std::string log;                 ///< --log FILE.csv
  std::string plot;                ///< --plot FILE.png
  bool measure_latency = false;
  double banner_timeout_s = 3.0;
};

/// Set by SIGINT / SIGTERM: tracking stops at the next frame, the log and plot are written.
extern std::atomic<bool> track_interrupted;

/// Returns the exit code: 0 done; 2 bad input; 4 the board failed; 130 interrupted.
int run_track(const TrackCommand& command, std::istream& in, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
