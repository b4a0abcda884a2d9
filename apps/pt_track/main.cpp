// pt_track's command line (CLI11); the work is in track_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_track/track_command.hpp"

namespace {

void set_interrupted(int) { pantilt::apps::track_interrupted = true; }

}  // namespace

int main(int argc, char** argv) {
  pantilt::apps::TrackCommand c;
  CLI::App app{
      "pt_track: keeps a moving target on a chosen pixel (--pixel, default the principal point) with a\n"
      "calibrated rig. Each detection becomes a point in the world frame, taken with the pose the rig\n"
      "had when the frame was exposed (the board's pulses over time: --command-latency, --slew), is\n"
      "filtered there (position and velocity), and the rig is aimed through the calibration at where\n"
      "the target will be when the frame after the move is exposed; a still target gets no commands\n"
      "(--dead-zone), a lost one is coasted half a second, then held (docs/tracking.md).\n"
      "--controller pid runs the hobby baseline instead: a PID per axis on the pixel error (--pid).\n\n"
      "Hardware: --device PORT (the board, or pt_fwsim's --link) and --camera SOURCE: a VideoCapture\n"
      "index/path/URL or openni2 with --target blob (a coloured disc or ball of --diameter m) or\n"
      "--target aruco[:ID] (an ArUco or AprilTag marker of --dictionary, --diameter m a side) or\n"
      "--target face (OpenCV's Haar cascade), or\n"
      "simtarget:PRESET[:SEED] beside pt_fwsim (a rendered disc, or the marker, moving as --motion says,\n"
      "in real time);\n"
      "--target json reads your own detector's lines on stdin instead of a camera: {\"u\": U, \"v\": V}\n"
      "with optional \"depth_m\", \"range_m\", \"time_s\" (exposure, on the host's steady clock), {} when\n"
      "not seen. No hardware: --sim PRESET[:SEED] (a simulated slewing board and camera on a simulated\n"
      "clock, faster than real time; --controller both runs the tracker and the PID on the same target).\n"
      "--measure-latency moves the pan servo and reports when the image starts to move.\n"
      "Motions: still, step[:DEG], constant[:DEG_PER_S], stops[:DEG_PER_S], sinusoid[:DEG], random[:DEG].\n\n"
      "Exit codes: 0 done; 2 bad input; 4 the device failed; 130 interrupted (the log and plot are written).",
      "pt_track"};
  app.set_version_flag("--version", std::string("pt_track (pantilt) ") + pantilt::kVersion);
  app.add_option("--calib", c.calibration, "Calibration file (pantilt-calibration/1 YAML)")->required();
  app.add_option("--device", c.device, "Serial port of the board (or pt_fwsim's --link)");
  app.add_option("--camera", c.camera, "Camera source: simtarget:PRESET[:SEED], openni2[:URI], or a VideoCapture index/path/URL");
  app.add_option("--sim", c.sim, "No hardware: the synthetic rig PRESET[:SEED] on a simulated clock");
  app.add_option("--sim-widths", c.sim_widths, "simtarget camera: pt_fwsim's widths file (default: DEVICE.widths)");
  app.add_option("--motion", c.motion, "Simulated target's path")->capture_default_str();
  app.add_option("--target", c.target,
                 "What to follow: blob, aruco[:ID] or face (in the camera's images), or json (lines on stdin)")
      ->capture_default_str();
  app.add_option("--cascade", c.cascade, "face: OpenCV's Haar cascade (default: opencv-data's frontal face)");
  app.add_option("--face-width", c.face_width_m, "face: its width, m, for its range")->capture_default_str();
  app.add_option("--dictionary", c.dictionary, "aruco: 4X4_50, 5X5_100, 6X6_250, ARUCO_ORIGINAL, or AprilTag's APRILTAG_16h5, APRILTAG_25h9, APRILTAG_36h11")->capture_default_str();
  app.add_option("--blob-low", c.blob_low, "The blob's colour range, lower B,G,R")->capture_default_str();
  app.add_option("--blob-high", c.blob_high, "The blob's colour range, upper B,G,R")->capture_default_str();
  app.add_option("--diameter", c.diameter_m, "The blob's diameter or the marker's side, m (its range from its size)")
      ->capture_default_str();
  app.add_option("--controller", c.controller, "pantilt, pid, or both (--sim)")->capture_default_str();
  app.add_option("--pid", c.pid, "The PID's gains KP,KI,KD: us per px, us per px s, us s per px")->capture_default_str();
  app.add_option("--pixel", c.pixel, "Pixel U,V the target is kept on (default: the principal point)");
  app.add_option("--seconds", c.seconds, "How long to track, s (board clock)")->capture_default_str();
  app.add_option("--slew", c.slew_us_per_s, "The servos' speed, us/s (0.15 s per 60 deg at 0.09 deg/us: 4400)")->capture_default_str();
  app.add_option("--command-latency", c.command_latency_s, "From a command to the servo moving, s (--measure-latency)")
      ->capture_default_str();
  app.add_option("--camera-latency", c.camera_latency_s, "From exposure to arrival, s: unstamped frames and --sim's camera")
      ->capture_default_str();
  app.add_option("--latency-sigma", c.latency_sigma_s,
                 "How much the latencies vary, 1 sigma, s: frames taken while a servo moves count for less")
      ->capture_default_str();
  app.add_option("--exposure", c.exposure_s,
                 "Each frame's exposure, s: the pose of a detection is the mean over it (and --sim's camera blurs over it)")
      ->capture_default_str();
  app.add_option("--dead-zone", c.dead_zone_us, "A servo within this many us of its aim is not moved")->capture_default_str();
  app.add_option("--fps", c.fps, "Simulated cameras' frame rate")->capture_default_str();
  app.add_option("--log", c.log, "Per-frame CSV: controller, times, detection, state, command (and the sim's true error)");
  app.add_option("--plot", c.plot, "PNG of the pixel error over time (the true error on simulated rigs)");
  app.add_flag("--measure-latency", c.measure_latency, "Move the pan servo and report when the image starts to move");
  app.add_option("--banner-timeout", c.banner_timeout_s, "Seconds to wait for the board's banner")->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  pantilt::apps::on_interrupt(set_interrupted);
  return pantilt::apps::run_track(c, std::cin, std::cout, std::cerr);
}
