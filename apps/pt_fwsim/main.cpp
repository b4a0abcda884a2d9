// pt_fwsim's command line (CLI11); the work is in fwsim_command.cpp.
#include <csignal>
#include <iostream>

#include "common/cli.hpp"
#include "pantilt/version.hpp"
#include "pt_fwsim/fwsim_command.hpp"

namespace {
std::atomic<bool> stop{false};
void on_signal(int) { stop = true; }
}  // namespace

int main(int argc, char** argv) {
  pantilt::apps::FwsimCommand c;
  CLI::App app{
      "pt_fwsim: runs the pantilt firmware ELF on a simulated ATmega328P at 16 MHz (simavr) and\n"
      "exposes its serial port as a pseudo-terminal, so every host tool talks to it exactly as\n"
      "to a real board (115200 baud, docs/protocol.md). The pty's path is printed (or linked with\n"
      "--link). The board starts, as an Uno does, when a client opens the port, and is reset on\n"
      "each new opening. Runs in real time until Ctrl-C (or --seconds of simulated time).\n"
      "Exit codes: 0 stopped; 2 bad input (no ELF, not an AVR ELF, no pty, --link not a symlink or in use).",
      "pt_fwsim"};
  app.set_version_flag("--version", std::string("pt_fwsim (pantilt) ") + pantilt::kVersion);
  const std::string found = pantilt::apps::default_firmware();
  app.add_option("firmware", c.firmware,
                 "The firmware ELF; default: the installed one (<prefix>/share/pantilt/firmware/pantilt.elf), "
                 "else the build tree's (build/<preset>/firmware/pantilt.elf); found: " +
                     (found.empty() ? std::string("none") : found));
  app.add_option("--link", c.link, "Also make this symlink to the pty (a symlink left by a pt_fwsim that is gone is replaced; one whose "
                 "pty is still open, or any other file, is refused; removed on exit)");
  app.add_flag("--fast", c.fast, "Run as fast as the host can instead of in real time");
  app.add_option("--seconds", c.seconds, "Stop after this much time: simulated once a client has opened the port, real while waiting for one "
                 "(0: until Ctrl-C)")->capture_default_str();
  app.add_flag("--quiet", c.quiet, "No message when a client opens the port");
  app.add_flag("--print-widths", c.print_widths,
               "Print 'widths pan P us tilt T us at S s' on stdout whenever a pulse width measured on D9/D10 changes");
  app.add_option("--widths-file", c.widths_file,
                 "Write the widths measured on D9/D10 here each 20 ms frame, as 'PAN_US TILT_US SIM_TIME_S' (atomically), "
                 "for pt_calibrate's sim camera; default with --link: LINK.widths (removed on exit; an existing file is replaced "
                 "only when it is a widths file a killed pt_fwsim left)");
  if (const auto exit_code = pantilt::apps::parse_or_exit_code(app, argc, argv)) return *exit_code;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return pantilt::apps::run_fwsim(c, std::cout, std::cerr, stop);
}
