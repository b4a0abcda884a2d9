// pt_aim's command line (CLI11); the work is in aim_command.cpp.
#include <iostream>
#include <map>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_aim/aim_command.hpp"

int main(int argc, char** argv) {
  using pantilt::AimSolver;
  pantilt::apps::AimCommand command;
  CLI::App app{
      "pt_aim: the pan and tilt that put a 3D target on the camera's optical axis (or on any\n"
      "pixel) of a calibrated pan-tilt rig. Prints the angles in degrees and the servo pulses\n"
      "in microseconds, the range along the ray, the residual and the solver's iterations, and,\n"
      "when the calibration has its uncertainty (pt_calibrate writes it), the aim's predicted\n"
      "1-sigma error at the target in mm and px, larger beyond the pulses the sweep saw.\n"
      "When the calibration has a servo's backlash, its pulse is the one that lands arriving\n"
      "from below. Without --device this is a dry run. With --device PORT the pulses (rounded\n"
      "to the firmware's 0.5 us step) go to the board, after a take-up move below them for a\n"
      "servo that would arrive from above, and pt_aim waits until its servos settled;\n"
      "--device PORT --pulses PAN_US,TILT_US moves to raw pulses (jogging, checking wiring).\n\n"
      "Exit codes: 0 aimed (and moved); 2 bad input (message on stderr); 3 the target cannot be\n"
      "reached (unreachable, outside the servo limits, or the solver did not converge); 4 the\n"
      "device failed (no such port, permission, not the pantilt firmware, no reply, refused).",
      "pt_aim"};
  app.set_version_flag("--version", std::string("pt_aim (pantilt) ") + pantilt::kVersion);
  app.add_option("--calib", command.calibration_path, "Calibration file (pantilt-calibration/1 YAML)");
  app.add_option("--target", command.target,
                 "Target X,Y,Z in metres in the world frame (the camera at rest, OpenCV axes: x right, "
                 "y down, z forward), e.g. --target=0.1,-0.2,2");
  app.add_option("--pixel", command.pixel, "Pixel U,V to put on the target (default: the principal point)");
  app.add_option("--from", command.from_us,
                 "Current pose as PAN_US,TILT_US: of several solutions the nearest is chosen "
                 "(default: the rest pulses)");
  const std::map<std::string, AimSolver> solvers{{"newton", AimSolver::newton},
                                                 {"jacobian-transpose", AimSolver::jacobian_transpose},
                                                 {"ideal", AimSolver::ideal}};
  app.add_option("--solver", command.solver,
                 "newton (default: Newton's method on the full model, to 1e-9 m), jacobian-transpose (the paper's "
                 "Algorithm 1, stops at 1 mm) or ideal (axes through the optical centre, closed form)")
      ->transform(CLI::CheckedTransformer(solvers, CLI::ignore_case).description(""))
      ->option_text("newton|jacobian-transpose|ideal");
  app.add_flag("--json", command.json,
               "Print one JSON object: status, pan_rad, tilt_rad, pan_us, tilt_us, range_m, residual_m, "
               "iterations, solver, message, warning, predicted_sigma_mm, predicted_sigma_px (the aim's 1-sigma "
               "error from the calibration's uncertainty; null when the file has none)");
  app.add_option("--device", command.device,
                 "Serial port of the board (e.g. /dev/ttyACM0, or pt_fwsim's pty): send the pulses");
  app.add_option("--pulses", command.pulses, "With --device: move to PAN_US,TILT_US without aiming");
  app.add_option("--settle-timeout", command.settle_timeout_s, "With --device: seconds to wait for the servos")
      ->capture_default_str();
  app.add_option("--banner-timeout", command.banner_timeout_s,
                 "With --device: seconds to wait for the board's banner after opening the port (an Uno resets "
                 "then; a board that does not reset is asked for its version after this)")
      ->capture_default_str();
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  return pantilt::apps::run_aim(command, std::cout, std::cerr);
}
