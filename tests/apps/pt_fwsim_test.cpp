// pt_fwsim as a host tool sees it: the firmware behind a pty, opened like a serial port; the
// board boots when the port is opened (banner), answers, and boots again on a new opening.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

extern char** environ;

namespace pantilt {
namespace {

namespace fs = std::filesystem;

/// A line from a non-blocking fd, waiting up to `seconds` of wall time.
std::string read_line(int fd, double seconds) {
  std::string line;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    char c;
    const ssize_t n = ::read(fd, &c, 1);
    if (n == 1) {
      if (c == '\n') return line;
      line += c;
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  return line + "<timeout>";
}

int open_port(const fs::path& link) {
  const int fd = ::open(link.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
  termios raw{};
  if (fd >= 0 && ::tcgetattr(fd, &raw) == 0) {
    cfmakeraw(&raw);
    ::tcsetattr(fd, TCSANOW, &raw);
  }
  return fd;
}

TEST(PtFwsim, TheBoardBehindThePtyAnswersLikeARealOneAndBootsOnEachOpening) {
  testing::TempDir dir;
  const fs::path link = dir.path() / "board";
  const std::string link_arg = "--link=" + link.string();
  const char* argv[] = {PT_FWSIM_PATH, PT_FIRMWARE_ELF, link_arg.c_str(), "--quiet", "--seconds=60", nullptr};
  pid_t pid = 0;
  ASSERT_EQ(posix_spawn(&pid, PT_FWSIM_PATH, nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  for (int i = 0; i < 500 && !fs::exists(link); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(link));
  for (int opening = 0; opening < 2; ++opening) {
    const int fd = open_port(link);
    ASSERT_GE(fd, 0);
    EXPECT_EQ(read_line(fd, 5.0).substr(0, 22), "pantilt-fw 1.1.0 ready") << "opening " << opening;
    ASSERT_EQ(::write(fd, "V\n", 2), 2);
    EXPECT_EQ(read_line(fd, 5.0).substr(0, 21), "ok V pantilt-fw 1.1.0");
    ASSERT_EQ(::write(fd, "M 1512.5 1400\n", 14), 14);
    EXPECT_EQ(read_line(fd, 5.0).substr(0, 17), "ok M 1512.5 1400*");
    // The widths measured on the pins are published beside the link (LINK.widths) each frame,
    // with the simulated time: the new ones within a frame or two.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::ifstream widths(link.string() + ".widths");
    double pan_us = 0.0;
    double tilt_us = 0.0;
    double time_s = 0.0;
    ASSERT_TRUE(widths >> pan_us >> tilt_us >> time_s);
    EXPECT_NEAR(pan_us, 1512.5, 0.25);
    EXPECT_NEAR(tilt_us, 1400.0, 0.25);
    EXPECT_GT(time_s, 0.1);
    ::close(fd);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ::kill(pid, SIGTERM);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  EXPECT_FALSE(fs::exists(link));  // removed on the way out
  EXPECT_FALSE(fs::exists(link.string() + ".widths"));
}

// With no firmware named, pt_fwsim runs the build tree's ELF (the installed one: the install
// test). A firmware that is missing, a directory or not an ELF (the .hex) is bad input (exit
// 2) named in the message; --link never replaces a file that is not a symlink.
TEST(PtFwsim, FindsItsFirmwareAndRefusesWhatIsNotOne) {
  testing::TempDir dir;
  std::ofstream(dir.path() / "pantilt.hex") << ":100000000C945C000C946E000C946E000C946E00CA\n";
  const struct {
    std::string firmware;
    std::string message;
  } bad[] = {{(dir.path() / "missing.elf").string(), "no such firmware ELF"},
             {dir.path().string(), "not a file"},
             {(dir.path() / "pantilt.hex").string(), "not an ELF file"}};
  for (const auto& b : bad) {
    const testing::ToolRun run = testing::run_tool(PT_FWSIM_PATH, b.firmware + " --fast --seconds 0.05", dir.path());
    EXPECT_EQ(run.exit_code, 2) << b.firmware;
    EXPECT_NE(run.err.find(b.firmware + ": " + b.message), std::string::npos) << run.err;
  }
  const fs::path keep = dir.path() / "notes.txt";
  std::ofstream(keep) << "mine\n";
  // No firmware named: the build tree's is found and checked, then the --link is refused.
  const testing::ToolRun linked = testing::run_tool(PT_FWSIM_PATH, "--fast --link " + keep.string(), dir.path());
  EXPECT_EQ(linked.exit_code, 2);
  EXPECT_NE(linked.err.find("--link " + keep.string() + " exists and is not a symlink: not replaced"),
            std::string::npos)
      << linked.err;
  EXPECT_EQ(testing::slurp(keep), "mine\n");
}

// Issue 29: a host program, a library or a truncated firmware is refused before simavr reads
// it; --widths-file never replaces a file (or removes a directory) pt_fwsim did not write;
// --seconds must be a finite time and counts while no client connects; a second pt_fwsim on a
// link whose pty is open is refused and the first keeps its link.
TEST(PtFwsim, RefusesWhatItCannotRunAndNeverTakesWhatIsNotItsOwn) {
  testing::TempDir dir;
  const std::string elf = testing::slurp(PT_FIRMWARE_ELF);
  std::ofstream(dir.path() / "truncated.elf", std::ios::binary) << elf.substr(0, elf.size() / 2);
  const struct {
    std::string arguments;
    std::string message;
  } bad[] = {{PT_FWSIM_PATH, "a 64-bit or big-endian ELF, a program for another machine"},
             {(dir.path() / "truncated.elf").string(), "truncated: the ELF's headers point past its end"},
             {std::string(PT_FIRMWARE_ELF) + " --seconds nan", "--seconds must be a finite number of seconds"},
             {std::string(PT_FIRMWARE_ELF) + " --seconds -1", "--seconds must be a finite number of seconds"},
             {std::string(PT_FIRMWARE_ELF) + " --widths-file " + dir.path().string(), "is not a widths file pt_fwsim left"},
             {std::string(PT_FIRMWARE_ELF) + " --widths-file " + (dir.path() / "mine.txt").string(),
              "is not a widths file pt_fwsim left: not replaced"}};
  std::ofstream(dir.path() / "mine.txt") << "my notes\n";
  for (const auto& b : bad) {
    const std::string seconds = b.arguments.find("--seconds") == std::string::npos ? " --seconds 0.05" : "";
    const testing::ToolRun run = testing::run_tool(PT_FWSIM_PATH, b.arguments + " --fast" + seconds, dir.path());
    EXPECT_EQ(run.exit_code, 2) << b.arguments;
    EXPECT_NE(run.err.find(b.message), std::string::npos) << b.arguments << ": " << run.err;
  }
  EXPECT_EQ(testing::slurp(dir.path() / "mine.txt"), "my notes\n");
  EXPECT_TRUE(fs::is_directory(dir.path()));
  // No client ever connects: --seconds still ends the run.
  const testing::ToolRun waited = testing::run_tool(PT_FWSIM_PATH, std::string(PT_FIRMWARE_ELF) + " --seconds 0.2", dir.path());
  EXPECT_EQ(waited.exit_code, 0) << waited.err;

  const fs::path link = dir.path() / "board";
  const std::string link_arg = "--link=" + link.string();
  const char* argv[] = {PT_FWSIM_PATH, PT_FIRMWARE_ELF, link_arg.c_str(), "--quiet", "--seconds=30", nullptr};
  pid_t first = 0;
  ASSERT_EQ(posix_spawn(&first, PT_FWSIM_PATH, nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  for (int i = 0; i < 200 && !fs::exists(link); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(fs::exists(link));
  const fs::path pty = fs::read_symlink(link);
  const testing::ToolRun second =
      testing::run_tool(PT_FWSIM_PATH, std::string(PT_FIRMWARE_ELF) + " --link " + link.string() + " --seconds 0.1", dir.path());
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_NE(second.err.find("which is still open (another pt_fwsim on this link?)"), std::string::npos) << second.err;
  EXPECT_EQ(fs::read_symlink(link), pty);
  ::kill(first, SIGTERM);
  int status = 0;
  ::waitpid(first, &status, 0);
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));  // the first removed its own link on exit
}

}  // namespace
}  // namespace pantilt
