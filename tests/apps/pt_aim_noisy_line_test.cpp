// pt_aim through a relay that corrupts or drops 1 % of the bytes each way between it and
// pt_fwsim (the real firmware on simavr): no wrong move is ever made and every command ends
// moved or reported as failed. Labelled slow: the sanitizers add nothing to a test of the
// protocol's resends that the dev pass does not find.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <random>
#include <string>
#include <thread>

#include "support/fwsim_process.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

namespace fs = std::filesystem;
using testing::run_tool;
using testing::ToolRun;

using testing::Fwsim;  // pt_fwsim in the background (tests/support/fwsim_process.hpp)

/// A pty for the host whose bytes go to and from the board's port, each byte corrupted (a bit
/// flipped) or dropped with probability `rate`, each way.
class NoisyRelay {
 public:
  NoisyRelay(const fs::path& board_port, double rate) : rate_(rate) {
    char name[256];
    termios raw{};
    cfmakeraw(&raw);
    EXPECT_EQ(::openpty(&host_master_, &host_slave_, name, &raw, nullptr), 0);
    path_ = name;
    board_ = ::open(board_port.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    termios board_raw{};
    ::tcgetattr(board_, &board_raw);
    cfmakeraw(&board_raw);
    ::tcsetattr(board_, TCSANOW, &board_raw);
    ::fcntl(host_master_, F_SETFL, ::fcntl(host_master_, F_GETFL) | O_NONBLOCK);
    thread_ = std::thread([this] { run(); });
  }
  ~NoisyRelay() {
    stop_ = true;
    thread_.join();
    ::close(board_);
    ::close(host_slave_);
    ::close(host_master_);
  }
  const std::string& path() const { return path_; }
  int damaged() const { return damaged_; }

 private:
  void forward(int from, int to, std::mt19937& rng) {
    char buffer[256];
    const ssize_t n = ::read(from, buffer, sizeof buffer);
    for (ssize_t i = 0; i < n; ++i) {
      const double u = std::uniform_real_distribution<double>(0, 1)(rng);
      if (u < rate_ / 2) {
        ++damaged_;
        continue;  // dropped
      }
      char c = buffer[i];
      if (u < rate_) {
        ++damaged_;
        c = char(c ^ (1 << (rng() % 8)));
      }
      if (::write(to, &c, 1) != 1) return;
    }
  }
  void run() {
    std::mt19937 rng(99);
    while (!stop_) {
      forward(host_master_, board_, rng);
      forward(board_, host_master_, rng);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
  double rate_;
  int host_master_ = -1;
  int host_slave_ = -1;
  int board_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> damaged_{0};
};

TEST(PtAimDevice, ThroughALineThatCorruptsOnePercentNoWrongMoveIsMade) {
  testing::TempDir dir;
  Fwsim board(dir.path());
  NoisyRelay relay(board.port(), 0.01);
  std::mt19937 rng(5);
  std::pair<double, double> previous{1500.0, 1500.0};
  int moved = 0;
  int failed = 0;
  for (int i = 0; i < 30; ++i) {
    const double pan = 1000 + 0.5 * double(rng() % 1600);
    const double tilt = 1000 + 0.5 * double(rng() % 1600);
    char pulses[64];
    std::snprintf(pulses, sizeof pulses, "%.1f,%.1f", pan, tilt);
    // The relay holds the board's port open: no reset, no banner to wait for.
    const ToolRun r = run_tool(PT_AIM_PATH, "--banner-timeout 0.2 --device " + relay.path() + " --pulses " + pulses, dir.path());
    if (r.exit_code != 0) std::cout << "failed as reported: " << r.err;
    const auto [measured_pan, measured_tilt] = board.last_widths(120);
    const bool at_new = std::abs(measured_pan - pan) < 0.25 && std::abs(measured_tilt - tilt) < 0.25;
    const bool at_old = std::abs(measured_pan - previous.first) < 0.25 && std::abs(measured_tilt - previous.second) < 0.25;
    if (r.exit_code == 0) {
      EXPECT_TRUE(at_new) << pulses << ": reported moved, measured " << measured_pan << ", " << measured_tilt;
      ++moved;
    } else {
      EXPECT_EQ(r.exit_code, 4) << r.err;
      EXPECT_FALSE(r.err.empty());
      // Failed: the board is where it was, or (the reply was lost) where it was told to go.
      EXPECT_TRUE(at_new || at_old) << pulses << ": failed and measured " << measured_pan << ", " << measured_tilt;
      ++failed;
    }
    if (at_new) previous = {pan, tilt};
  }
  std::cout << moved << " moved, " << failed << " reported failed, " << relay.damaged() << " bytes damaged\n";
  EXPECT_GT(relay.damaged(), 0);
  EXPECT_GT(moved, 20);
}

}  // namespace
}  // namespace pantilt
