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
};

/// Runs the command; the result goes to `out`, problems to `err`. Returns the exit code:
/// 0 aimed, 2 bad input, 3 the target cannot be reached.
int run_aim(const AimCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
