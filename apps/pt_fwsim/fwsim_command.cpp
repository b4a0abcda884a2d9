// pt_fwsim: the board runs in simavr; its UART is bridged to the master side of a pty whose
// slave path is printed (and linked, with --link). The board is held in reset until a client
// opens the pty (serial libraries flush input on open, so a banner sent before would be
// lost), and reset again on each new opening, as an Uno is reset by DTR. The master reports
// POLLHUP while no one holds the slave open. Paced to real time unless --fast.
#include "pt_fwsim/fwsim_command.hpp"

#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <vector>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <thread>

#include "common/parse.hpp"
#include "pantilt/fwsim/sim_board.hpp"
#include "pantilt/io/atomic_file.hpp"

namespace pantilt::apps {

namespace {

/// The pty pair; the slave end is closed at once (clients open it by name).
struct Pty {
  int master = -1;
  std::string slave_path;
  ~Pty() {
    if (master >= 0) ::close(master);
  }
};

Pty open_pty() {
  Pty pty;
  int slave = -1;
  char name[256];
  termios raw{};
  cfmakeraw(&raw);
  if (::openpty(&pty.master, &slave, name, &raw, nullptr) != 0) throw std::runtime_error("cannot open a pseudo-terminal");
  pty.slave_path = name;
  ::close(slave);
  ::fcntl(pty.master, F_SETFL, ::fcntl(pty.master, F_GETFL) | O_NONBLOCK);
  return pty;
}

bool client_connected(int master) {
  pollfd p{master, POLLIN, 0};
  ::poll(&p, 1, 0);
  return (p.revents & POLLHUP) == 0;
}

/// Refuses a firmware file that is missing, not a regular file or not an ELF (simavr would
/// try to run anything).
void check_firmware(const std::string& path) {
  if (path.empty()) {
    throw std::runtime_error("no firmware ELF given and none installed (share/pantilt/firmware/pantilt.elf) or built");
  }
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such firmware ELF");
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": not a file (a firmware ELF is)");
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, 4);
  if (!in || magic[0] != 0x7f || magic[1] != 'E' || magic[2] != 'L' || magic[3] != 'F') {
    throw std::runtime_error(path + ": not an ELF file (the firmware is pantilt.elf, not the .hex)");
  }
}

/// Whether `path` holds what pt_fwsim writes as a widths file ("PAN_US TILT_US SIM_TIME_S"
/// on one line): a previous run's, left when it was killed, which may be replaced. Anything
/// else there is someone else's.
bool is_widths_file(const std::filesystem::path& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(path, error)) ||
      std::filesystem::file_size(path, error) > 64) {
    return false;
  }
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  double pan = 0.0, tilt = 0.0, time = 0.0;
  char rest = 0;
  return std::sscanf(line.c_str(), "%lf %lf %lf %c", &pan, &tilt, &time, &rest) == 3 && in.peek() == EOF;
}

/// Refuses a --link that another running pt_fwsim holds (a symlink to a pty that is still
/// open: /dev/pts/N exists while its master is open) or that is not a symlink.
void check_link(const std::string& link) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::symlink_status(link, error);
  if (!fs::exists(status)) return;
  if (!fs::is_symlink(status)) throw std::runtime_error("--link " + link + " exists and is not a symlink: not replaced");
  const fs::path target = fs::read_symlink(link, error);
  if (fs::exists(target, error)) {
    throw std::runtime_error("--link " + link + " leads to " + target.string() +
                             ", which is still open (another pt_fwsim on this link?): stop it, or choose another --link");
  }
}

}  // namespace

std::string default_firmware() {
  std::error_code error;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) return "";
  for (const char* relative : {"../share/pantilt/firmware/pantilt.elf", "../firmware/pantilt.elf"}) {
    const std::filesystem::path candidate = exe.parent_path() / relative;
    if (std::filesystem::is_regular_file(candidate, error)) return candidate.lexically_normal().string();
  }
  return "";
}

int run_fwsim(const FwsimCommand& command, std::ostream& out, std::ostream& err, const std::atomic<bool>& stop) {
  try {
    const std::string firmware = command.firmware.empty() ? default_firmware() : command.firmware;
    check_firmware(firmware);
    if (!(command.seconds >= 0.0) || !std::isfinite(command.seconds)) {
      throw std::runtime_error("--seconds must be a finite number of seconds, 0 or more (0: until Ctrl-C)");
    }
    if (!command.link.empty()) check_link(command.link);
    const std::string widths_file =
        !command.widths_file.empty() ? command.widths_file : command.link.empty() ? "" : command.link + ".widths";
    std::error_code error;
    if (!widths_file.empty() && std::filesystem::exists(std::filesystem::symlink_status(widths_file, error)) &&
        !is_widths_file(widths_file)) {
      throw std::runtime_error(widths_file + " exists and is not a widths file pt_fwsim left: not replaced (choose another " +
                               (command.widths_file.empty() ? std::string("--link") : std::string("--widths-file")) + ")");
    }
    fwsim::SimBoard board(firmware);
    Pty pty = open_pty();
    if (!command.link.empty()) {
      std::filesystem::remove(command.link);  // a symlink whose pty is gone (check_link)
      std::filesystem::create_symlink(pty.slave_path, command.link);
    }
    out << "pt_fwsim: the board's serial port is " << (command.link.empty() ? pty.slave_path : command.link)
        << (command.link.empty() ? "" : " -> " + pty.slave_path) << std::endl;
    constexpr double kSliceMs = 1.0;
    double simulated_ms = 0.0;
    bool connected = false;
    bool started = false;
    bool wrote_widths = false;
    char buffer[256];
    double latest[2] = {0.0, 0.0};
    double printed[2] = {0.0, 0.0};
    bool fresh[2] = {false, false};  // a width measured since the widths file was written
    // Paced against the wall clock from the first opening (real time unless --fast).
    auto start = std::chrono::steady_clock::now();
    double paced_from_ms = 0.0;
    while (!stop && (command.seconds <= 0.0 || simulated_ms < command.seconds * 1e3)) {
      const bool now_connected = client_connected(pty.master);
      if (now_connected && !connected) {
        board.reset();  // as DTR resets an Uno when the port is opened
        if (!started) {
          start = std::chrono::steady_clock::now();
          paced_from_ms = simulated_ms;  // the wait for the client is not run again
        }
        if (!command.quiet) err << "pt_fwsim: a client opened the port; the board reset" << std::endl;
      }
      connected = now_connected;
      started = started || connected;
      if (!started) {
        // Held in reset until the first client opens the port; from then on it runs, as a
        // board does whether or not anyone listens. The wait counts toward --seconds.
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        simulated_ms += 5.0;
        continue;
      }
      const ssize_t n = connected ? ::read(pty.master, buffer, sizeof buffer) : 0;
      if (n > 0) board.send(std::string(buffer, std::size_t(n)));
      board.run_ms(kSliceMs);
      simulated_ms += kSliceMs;
      if (command.print_widths || !widths_file.empty()) {
        // The widths measured on the pins (edges in CPU cycles): published each frame, printed
        // when either changed by more than the edge timing's resolution.
        for (int joint = 0; joint < 2; ++joint) {
          const std::vector<double> widths = board.take_widths(joint);
          if (!widths.empty()) latest[joint] = widths.back();
          fresh[joint] = fresh[joint] || !widths.empty();
        }
        // Once a frame: when both pulses of it have ended.
        if (fresh[0] && fresh[1] && !widths_file.empty()) {
          fresh[0] = fresh[1] = false;
          char line[96];
          std::snprintf(line, sizeof line, "%.3f %.3f %.4f\n", latest[0], latest[1], board.now_ms() / 1e3);
          io::write_file_atomically(widths_file, line);
          wrote_widths = true;
        }
        if (command.print_widths && (std::abs(latest[0] - printed[0]) > 0.3 || std::abs(latest[1] - printed[1]) > 0.3)) {
          char line[96];
          std::snprintf(line, sizeof line, "widths pan %.2f us tilt %.2f us at %.3f s", latest[0], latest[1],
                        board.now_ms() / 1e3);
          out << line << std::endl;
          printed[0] = latest[0];
          printed[1] = latest[1];
        }
      }
      const std::string output = board.take_output();
      if (connected && !output.empty() && ::write(pty.master, output.data(), output.size()) < 0) {
        // The client went away mid-write: what the board sent is lost, as on a real line.
      }
      if (!command.fast) {
        std::this_thread::sleep_until(start + std::chrono::microseconds(std::int64_t((simulated_ms - paced_from_ms) * 1e3)));
      }
    }
    // Only what this run made: the link while it still leads to this pty, the widths file
    // when this run wrote it.
    if (!command.link.empty() && std::filesystem::read_symlink(command.link, error) == pty.slave_path) {
      std::filesystem::remove(command.link, error);
    }
    if (wrote_widths && is_widths_file(widths_file)) std::filesystem::remove(widths_file, error);
    return kExitOk;
  } catch (const std::exception& e) {
    err << "pt_fwsim: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
