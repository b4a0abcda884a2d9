/// @file view.hpp
/// Click to aim (pt_view, Python's pantilt.view): a live window (OpenCV highgui) with the
/// camera's image, the board's corners when it is in view, where the calibrated pan and tilt
/// axes pass at the board's pose, and the chosen pixel. A click turns the clicked pixel into a
/// world point at the pose the board is at (a board corner within 6 px of the click; else the
/// depth there on RGB-D, the median of a 5 x 5 window; else, on RGB, the board's plane; failing
/// those, ViewOptions::range_m along its ray) and aims the rig to put it on the chosen pixel, arriving from below
/// (closed-loop when asked and the click was on a corner: capture/closed_loop.hpp). Keys jog,
/// switch the overlay, save the frame, quit. Any camera and board (capture::Camera,
/// device::ServoLink); every wait is on the board's clock.
///
/// Each action is one line to ViewOptions::log ("showing 1920 x 1080 frames", "click at U,V",
/// "aimed at X,Y,Z m: pan P us, tilt T us", "jogged to ...", "saved PATH"); what a click could
/// not do, to ViewOptions::warn. Scripts and tests (an X server, xdotool) read them.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/capture/camera.hpp"
#include "pantilt/core/pan_tilt_model.hpp"
#include "pantilt/device/servo_link.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::view {

struct ViewOptions {
  /// The pixel a click is put on; the principal point if empty.
  std::optional<Eigen::Vector2d> pixel;
  /// > 0: a click with no depth there and no board in view is this far along its ray, m.
  double range_m = 0.0;
  /// A click on a board corner aims closed-loop (the corner found again in each look).
  bool correct = false;
  double jog_us = 5.0;        ///< the jog keys' step
  double settle_s = 0.3;      ///< after the board reports a move settled, s (board clock)
  double move_timeout_s = 10.0;
  std::filesystem::path save_dir = ".";  ///< 's' saves view_NNN.png here
  int frames = 0;             ///< > 0: stop after this many frames; 0: until 'q' or Esc
  std::string window = "pt_view";
  std::function<void(const std::string&)> log;   ///< each action
  std::function<void(const std::string&)> warn;  ///< what a click could not do
  std::function<bool()> cancelled;               ///< asked each frame: true closes the window
};

struct ViewResult {
  int frames = 0;  ///< frames shown
  int aims = 0;    ///< clicks aimed at
  std::vector<std::filesystem::path> saved;
};

/// Opens the window and runs until 'q', Esc, `frames` or `cancelled`; the model is narrowed to
/// the board's limits (device::within_board_limits), `rig` gives the board and the depth scale
/// (its camera is replaced by the model's). Throws InputError (bad options),
/// device::DeviceError (the board).
ViewResult run_view(device::ServoLink& link, capture::Camera& camera, const PanTiltModel& model, const io::DatasetRig& rig,
                    const ViewOptions& options = {});

}  // namespace pantilt::view
