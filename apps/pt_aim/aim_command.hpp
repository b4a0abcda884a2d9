// pt_aim's work, apart from its command line: read the calibration, aim, report.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>

#include "pantilt/core/aim.hpp"

namespace pantilt::apps {

struct AimCommand {
  std::string calibration_path;
  std::string target;                  // "X,Y,Z" in metres, world (rest camera) frame
  std::optional<std::string> pixel;    // "U,V"
  std::optional<std::string> from_us;  // "PAN_US,TILT_US"
  AimSolver solver = AimSolver::newton;
  bool json = false;
  std::optional<std::string> device;   // serial port of the board: send the pulses
  std::optional<std::string> pulses;   // "PAN_US,TILT_US": move to these (with --device), no aim
  double settle_timeout_s = 5.0;
  double banner_timeout_s = 3.0;       // wait for the board's banner after opening the port
};

/// Runs the command; the result goes to `out`, problems to `err`. Returns the exit code:
/// 0 aimed (and, with a device, moved and settled), 2 bad input, 3 the target cannot be
/// reached, 4 the device failed.
int run_aim(const AimCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
