// pt_fwsim as a background process for end-to-end tests of the host tools against the real
// firmware on the simulated board.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

extern char** environ;

namespace pantilt::testing {

namespace fs = std::filesystem;

/// pt_fwsim in the background, its pty linked as DIR/board, its printed widths in
/// DIR/widths.txt and its published ones in DIR/board.widths; stopped on destruction.
class FwsimProcess {
 public:
  FwsimProcess(const fs::path& dir, const char* fwsim_path, const char* elf)
      : link_(dir / "board"), widths_(dir / "widths.txt") {
    const std::string link = "--link=" + link_.string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, widths_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const char* argv[] = {fwsim_path, elf, link.c_str(), "--quiet", "--print-widths", "--seconds=120", nullptr};
    EXPECT_EQ(posix_spawn(&pid_, fwsim_path, &actions, nullptr, const_cast<char**>(argv), environ), 0);
    posix_spawn_file_actions_destroy(&actions);
    for (int i = 0; i < 500 && !fs::exists(link_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ~FwsimProcess() { stop(SIGTERM); }
  /// Ends the board now: SIGKILL, as unplugging it would (the destructor stops it with SIGTERM).
  void stop(int signal = SIGKILL) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = 0;
  }
  const fs::path& port() const { return link_; }
  /// The last widths pt_fwsim measured (pan, tilt), after `wait_ms` of wall time.
  std::pair<double, double> last_widths(int wait_ms = 150) const {
    std::this_thread::sleep_for(std::chrono::milliseconds(wait_ms));
    std::ifstream file(widths_);
    std::string line;
    std::string last;
    while (std::getline(file, line)) {
      if (line.rfind("widths ", 0) == 0) last = line;
    }
    std::smatch m;
    if (!std::regex_search(last, m, std::regex("pan ([0-9.]+) us tilt ([0-9.]+) us"))) return {0.0, 0.0};
    return {std::stod(m[1]), std::stod(m[2])};
  }

 private:
  fs::path link_;
  fs::path widths_;
  pid_t pid_ = 0;
};

#if defined(PT_FWSIM_PATH) && defined(PT_FIRMWARE_ELF)
/// The build's pt_fwsim running the build's firmware, for the tests given their paths.
class Fwsim : public FwsimProcess {
 public:
  explicit Fwsim(const fs::path& dir) : FwsimProcess(dir, PT_FWSIM_PATH, PT_FIRMWARE_ELF) {}
};
#endif

}  // namespace pantilt::testing
