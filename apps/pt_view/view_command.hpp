// pt_view's work, apart from its command line: a live window (OpenCV highgui) with the camera's
// image and overlays; a click aims the rig so that the clicked point lands on the chosen pixel.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

namespace pantilt::apps {

struct ViewCommand {
  std::string calibration;  ///< --calib
  std::string device;       ///< --device PORT
  std::string camera;       ///< --camera SOURCE
  std::string rig;          ///< --rig rig.yaml (the board: its plane for a click on RGB)
  std::string sim_widths;
  std::string pixel;        ///< "U,V"; empty: the principal point
  double range_m = 0.0;     ///< > 0: a click is this far along its ray (no depth, no board needed)
  bool correct = false;     ///< a click on a board corner aims closed-loop (capture/closed_loop.hpp)
  double jog_us = 5.0;      ///< the arrow keys' step
  double settle_s = 0.3;
  std::string save_dir = ".";  ///< 's' saves view_NNN.png here
  double banner_timeout_s = 3.0;
  int frames = 0;           ///< > 0: stop after this many frames (scripts); 0: until 'q'
};

/// Returns the exit code: 0 after 'q' or Esc (or --frames); 2 bad input; 4 the board failed.
int run_view(const ViewCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
