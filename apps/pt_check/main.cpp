// pt_check's command line (CLI11); the work is in check_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_check/check_command.hpp"

namespace {

void set_interrupted(int) { pantilt::apps::check_interrupted = true; }

}  // namespace

int main(int argc, char** argv) {
  pantilt::apps::CheckCommand c;
  CLI::App app{
      "pt_check: how well a calibrated rig aims, measured by its own camera (the paper's targeting\n"
      "experiment on your rig, no ground truth needed). Put the checkerboard where the calibration\n"
      "saw it at rest. pt_check moves to rest and measures the board's corners there (the mean of\n"
      "--rest-looks arrivals; in 3D from depth, or from the board's pose by PnP with the calibration's\n"
      "intrinsics), then aims each corner in turn at the chosen pixel (--pixel, default the principal\n"
      "point), arriving from below as the calibration's pulses assume, waits --settle, finds the\n"
      "board again and measures where that corner landed: its pixel against the chosen one (px) and\n"
      "its 3D position against the point the aim predicted (mm). Prints RMSE and MAE as pt_eval does;\n"
      "with --out DIR writes check.md, check.csv (every target) and check.png (the paper's Figure 4).\n"
      "A corner the camera cannot find at its pose (the board cut off by the image edge) is named and\n"
      "left out. The errors include the servos' settling scatter at each aim (a few us of deadband).\n"
      "With --correct each aim is closed-loop: the camera looks again and the pulses are corrected\n"
      "until the corner lies within --tolerance px (the figures are then the corrected landings).\n"
      "Camera sources as pt_calibrate's: sim:PRESET[:SEED] (with pt_fwsim), openni2[:URI], or an OpenCV\n"
      "VideoCapture index, path or URL; a real camera needs --rig rig.yaml for the board.\n\n"
      "Exit codes: 0 checked; 2 bad input (no board at rest, a bad option; nothing written); 4 the\n"
      "device failed; 130 interrupted (Ctrl-C; nothing written).",
      "pt_check"};
  app.set_version_flag("--version", std::string("pt_check (pantilt) ") + pantilt::kVersion);
  app.add_option("--calib", c.calibration, "Calibration file to check (pantilt-calibration/1 YAML)")->required();
  app.add_option("--device", c.device, "Serial port of the board (e.g. /dev/ttyACM0, or pt_fwsim's --link)")->required();
  app.add_option("--camera", c.camera, "Camera source: sim:PRESET[:SEED], openni2[:URI], or a VideoCapture index/path/URL")
      ->required();
  app.add_option("--rig", c.rig, "rig.yaml with the board (cols, rows, square_m) and the image size; sim cameras know theirs");
  app.add_option("--pixel", c.pixel, "Pixel U,V each target is put on (default: the calibration's principal point)");
  app.add_option("--settle", c.settle_s, "Seconds to wait after the board reports a move settled")->capture_default_str();
  app.add_option("--rest-looks", c.rest_looks,
                 "Arrivals at rest averaged into the targets (each settles elsewhere in the deadband, an error "
                 "every target would share)")
      ->capture_default_str();
  app.add_option("--targets", c.targets, "At most this many corners, spread over the board (0: every corner)")
      ->capture_default_str();
  app.add_flag("--correct", c.correct,
               "Closed loop: after each aim look again and correct the pulses through the calibration's Jacobian "
               "until the corner is within --tolerance of the pixel or --looks frames were taken (docs/aiming.md)");
  app.add_option("--tolerance", c.tolerance_px, "With --correct: px")->capture_default_str();
  app.add_option("--looks", c.looks, "With --correct: frames at most per target, the first included")->capture_default_str();
  app.add_option("--out", c.out_dir, "Directory for check.md, check.csv and check.png");
  app.add_option("--sim-widths", c.sim_widths, "sim camera: pt_fwsim's widths file (default: DEVICE.widths)");
  app.add_option("--banner-timeout", c.banner_timeout_s, "Seconds to wait for the board's banner after opening the port")
      ->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  pantilt::apps::on_interrupt(set_interrupted);
  return pantilt::apps::run_check(c, std::cout, std::cerr);
}
