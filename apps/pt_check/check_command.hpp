// pt_check's work, apart from its command line: the targeting experiment on the user's own rig
// (eval/check.hpp), its table, CSV and chart.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

namespace pantilt::apps {

struct CheckCommand {
  std::string calibration;  ///< --calib
  std::string device;       ///< --device PORT
  std::string camera;       ///< --camera SOURCE
  std::string rig;          ///< --rig rig.yaml (a real camera's board); sim cameras know theirs
  std::string sim_widths;
  std::string pixel;        ///< "U,V"; empty: the principal point
  double settle_s = 0.5;
  int rest_looks = 8;
  int targets = 0;          ///< at most this many; 0: every corner
  bool correct = false;     ///< closed loop: look again and correct each aim
  double tolerance_px = 0.5;
  int looks = 5;
  std::string out_dir;      ///< check.md, check.csv (per target) and check.png written here
  double banner_timeout_s = 3.0;
};

/// Set by SIGINT / SIGTERM: the check stops before its next move.
extern std::atomic<bool> check_interrupted;

/// Returns the exit code: 0 checked; 2 bad input (no board at rest, a bad option); 4 the board
/// failed; 130 interrupted. Nothing is written unless the check completes.
int run_check(const CheckCommand& command, std::ostream& out, std::ostream& err);

}  // namespace pantilt::apps
