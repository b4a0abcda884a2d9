// pt_view's command line (CLI11); the work is in view_command.cpp.
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_view/view_command.hpp"

int main(int argc, char** argv) {
  pantilt::apps::ViewCommand c;
  CLI::App app{
      "pt_view: click to aim. A live window with the camera's image, the board's corners when it is in\n"
      "view, where the calibrated pan (blue) and tilt (orange) axes pass, and the chosen pixel (the\n"
      "red cross: --pixel, default the principal point). A click aims the rig so that the clicked point\n"
      "lands on the chosen pixel: the point at its depth (RGB-D), on the board's plane (RGB, the board\n"
      "in view), or --range metres along the click's ray; a click on a board corner aims at that corner,\n"
      "closed-loop with --correct (looked at again and corrected, docs/aiming.md). Each aim and jog\n"
      "arrives from below (backlash) and is printed on stdout. Keys: arrows or h/l (pan), k/j (tilt)\n"
      "jog by --jog us; o the overlay; s saves the frame as view_NNN.png in --save-dir; q or Esc quits.\n\n"
      "Exit codes: 0 quit; 2 bad input; 4 the device failed.",
      "pt_view"};
  app.set_version_flag("--version", std::string("pt_view (pantilt) ") + pantilt::kVersion);
  app.add_option("--calib", c.calibration, "Calibration file (pantilt-calibration/1 YAML)")->required();
  app.add_option("--device", c.device, "Serial port of the board (or pt_fwsim's --link)")->required();
  app.add_option("--camera", c.camera, "Camera source: sim:PRESET[:SEED], openni2[:URI], or a VideoCapture index/path/URL")
      ->required();
  app.add_option("--rig", c.rig, "rig.yaml (the board, the image size); sim cameras know theirs");
  app.add_option("--pixel", c.pixel, "Pixel U,V a click is put on (default: the principal point)");
  app.add_option("--range", c.range_m, "Metres along the click's ray when there is no depth or board (0: off)")
      ->capture_default_str();
  app.add_flag("--correct", c.correct, "A click on a board corner aims closed-loop");
  app.add_option("--jog", c.jog_us, "The arrow keys' step, us")->capture_default_str();
  app.add_option("--settle", c.settle_s, "Seconds to wait after the board reports a move settled")->capture_default_str();
  app.add_option("--save-dir", c.save_dir, "Where s saves frames")->capture_default_str();
  app.add_option("--frames", c.frames, "Stop after this many frames (0: until q)")->capture_default_str();
  app.add_option("--sim-widths", c.sim_widths, "sim camera: pt_fwsim's widths file (default: DEVICE.widths)");
  app.add_option("--banner-timeout", c.banner_timeout_s, "Seconds to wait for the board's banner")->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  return pantilt::apps::run_view(c, std::cout, std::cerr);
}
