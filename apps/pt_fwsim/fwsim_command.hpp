// pt_fwsim's work, apart from its command line: the firmware ELF on a simulated board behind
// a pseudo-terminal.
#pragma once

#include <atomic>
#include <iosfwd>
#include <string>

namespace pantilt::apps {

struct FwsimCommand {
  /// The ELF; empty: the installed one (../share/pantilt/firmware/pantilt.elf from the
  /// executable's folder), else the build tree's (../firmware/pantilt.elf).
  std::string firmware;
  std::string link;       ///< optional: a symlink to the pty's path
  bool fast = false;      ///< as fast as the host runs, not in real time
  double seconds = 0.0;   ///< stop after this much simulated time (0: run until stopped)
  bool quiet = false;     ///< no per-connection messages
  bool print_widths = false;  ///< a line on stdout whenever a measured pulse width changes
  /// The measured widths written here each PWM frame ("PAN_US TILT_US SIM_TIME_S", atomically),
  /// for the sim camera of a live session; empty: LINK.widths with --link, else none.
  std::string widths_file;
};

/// The firmware pt_fwsim runs when none is named: the installed ELF, else the build tree's;
/// empty when neither exists.
std::string default_firmware();

/// Returns the exit code: 0 stopped (signal or --seconds); 2 bad input (no ELF, not an ELF, no
/// pty, a --link that exists and is not a symlink).
/// `stop` ends the run from another thread or a signal handler.
int run_fwsim(const FwsimCommand& command, std::ostream& out, std::ostream& err, const std::atomic<bool>& stop);

}  // namespace pantilt::apps
