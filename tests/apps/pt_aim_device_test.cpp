// pt_aim with a board: pt_aim -> pty -> pt_fwsim (the real firmware ELF on simavr), the pulse
// widths measured on the simulated pins equal to the pulses pt_aim computed within the 0.5 us
// step; the clear errors; a scripted board whose replies are not what was commanded is a
// device error. (Through a line that corrupts bytes: pt_aim_noisy_line_test.cpp.)
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <regex>
#include <string>
#include <thread>

#include "pantilt/device/servo_link.hpp"
#include "support/fwsim_process.hpp"
#include "support/run_tool.hpp"
#include "support/temp_dir.hpp"

namespace pantilt {
namespace {

namespace fs = std::filesystem;
using testing::run_tool;
using testing::ToolRun;

using testing::Fwsim;  // pt_fwsim in the background (tests/support/fwsim_process.hpp)

std::pair<double, double> firmware_steps(const std::string& out) {
  std::smatch pan;
  std::smatch tilt;
  const std::string text = out;
  std::regex_search(text, pan, std::regex("pan .*firmware step: ([0-9.]+) us"));
  std::regex_search(text, tilt, std::regex("tilt .*firmware step: ([0-9.]+) us"));
  return {pan.empty() ? 0.0 : std::stod(pan[1]), tilt.empty() ? 0.0 : std::stod(tilt[1])};
}

TEST(PtAimDevice, TheMeasuredWidthsAreThePulsesPtAimComputed) {
  testing::TempDir dir;
  Fwsim board(dir.path());
  ASSERT_TRUE(fs::exists(board.port()));
  for (const char* target : {"0.3,-0.2,2.0", "-0.3,0.25,1.5", "0.05,0.1,3.0"}) {
    const ToolRun r = run_tool(PT_AIM_PATH,
                               std::string("--calib ") + PANTILT_SOURCE_DIR + "/examples/paper-rig.yaml --target=" + target +
                                   " --device " + board.port().string(),
                               dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("settled"), std::string::npos) << r.out;
    const auto [pan, tilt] = firmware_steps(r.out);
    const auto [measured_pan, measured_tilt] = board.last_widths();
    // Edges are timed to the instruction (0.06-0.2 us); the firmware's step is 0.5 us.
    EXPECT_NEAR(measured_pan, pan, 0.25) << target;
    EXPECT_NEAR(measured_tilt, tilt, 0.25) << target;
  }
  const ToolRun raw = run_tool(PT_AIM_PATH, "--device " + board.port().string() + " --pulses 1234.5,1765", dir.path());
  ASSERT_EQ(raw.exit_code, 0) << raw.err;
  const auto [pan, tilt] = board.last_widths();
  EXPECT_NEAR(pan, 1234.5, 0.25);
  EXPECT_NEAR(tilt, 1765.0, 0.25);
}

// A calibration with backlash: a servo that would arrive from above (below its rest pulse,
// where the board parks after the reset) first goes to a take-up pulse; the widths end at the
// aim's pulses all the same.
TEST(PtAimDevice, AServoArrivingFromAboveTakesUpTheBacklashFirst) {
  testing::TempDir dir;
  Fwsim board(dir.path());
  std::string calibration = testing::slurp(fs::path(PANTILT_SOURCE_DIR) / "examples/paper-rig.yaml");
  calibration = std::regex_replace(calibration, std::regex("max_us: ([0-9]+)\n"), "max_us: $1\n  backlash_us: 3\n");
  const fs::path calib = dir.path() / "backlash.yaml";
  std::ofstream(calib) << calibration;
  int took_up = 0;
  for (const char* target : {"0.3,-0.2,2.0", "-0.3,0.25,1.5"}) {
    const ToolRun r = run_tool(PT_AIM_PATH, "--calib " + calib.string() + " --target=" + target + " --device " +
                                                board.port().string(), dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto [pan, tilt] = firmware_steps(r.out);
    const bool from_above = pan < 1500.0 || tilt < 1500.0;
    EXPECT_EQ(r.out.find("took up the backlash") != std::string::npos, from_above) << r.out;
    took_up += from_above ? 1 : 0;
    const auto [measured_pan, measured_tilt] = board.last_widths();
    EXPECT_NEAR(measured_pan, pan, 0.25) << target;
    EXPECT_NEAR(measured_tilt, tilt, 0.25) << target;
  }
  EXPECT_GE(took_up, 1);  // the two targets lie on opposite sides of the rest pose
}

TEST(PtAimDevice, DeviceProblemsExitFourWithAClearMessage) {
  testing::TempDir dir;
  Fwsim board(dir.path());
  const ToolRun refused = run_tool(PT_AIM_PATH, "--device " + board.port().string() + " --pulses 2450,1500", dir.path());
  EXPECT_EQ(refused.exit_code, 4);
  EXPECT_NE(refused.err.find("refused the move: error:3 pan 2450 outside 600..2400"), std::string::npos) << refused.err;
  const ToolRun absent = run_tool(PT_AIM_PATH, "--device " + (dir.path() / "nothing").string() + " --pulses 1500,1500", dir.path());
  EXPECT_EQ(absent.exit_code, 4);
  EXPECT_NE(absent.err.find("no such port"), std::string::npos) << absent.err;
  // Something that is not the firmware: a pty nobody answers on.
  int master = -1;
  int slave = -1;
  char name[256];
  ASSERT_EQ(::openpty(&master, &slave, name, nullptr, nullptr), 0);
  const ToolRun silent = run_tool(PT_AIM_PATH, std::string("--device ") + name + " --pulses 1500,1500", dir.path());
  EXPECT_EQ(silent.exit_code, 4);
  EXPECT_NE(silent.err.find("no valid reply"), std::string::npos) << silent.err;
  ::close(slave);
  ::close(master);
}

// Issue 29: the board's limits (600..2400 us on pt_fwsim) bound the aim before anything moves:
// a target the calibration's 500..2500 us would reach at 510 us is out of the board's limits
// (exit 3, nothing moved), and is aimed without --device; a second program on the port is told
// the port is in use, not to check the baud rate.
TEST(PtAimDevice, TheBoardsLimitsBoundTheAimAndThePortIsOneProgramsAtATime) {
  testing::TempDir dir;
  Fwsim board(dir.path());
  const std::string calib = std::string("--calib ") + PANTILT_SOURCE_DIR + "/examples/paper-rig.yaml --target=2,0,0.3";
  const ToolRun offline = run_tool(PT_AIM_PATH, calib, dir.path());
  ASSERT_EQ(offline.exit_code, 0) << offline.err;
  const auto [pan_us, tilt_us] = firmware_steps(offline.out);
  ASSERT_LT(pan_us, 600.0);
  const ToolRun limited = run_tool(PT_AIM_PATH, calib + " --device " + board.port().string(), dir.path());
  EXPECT_EQ(limited.exit_code, 3) << limited.err;
  EXPECT_NE(limited.err.find("out_of_limits"), std::string::npos) << limited.err;
  EXPECT_NE(limited.err.find("within the board's limits: pan 600.0..2400.0 us"), std::string::npos) << limited.err;
  EXPECT_EQ(limited.out.find("moved to"), std::string::npos) << limited.out;

  device::SerialOptions options;
  const std::unique_ptr<device::ServoLink> holder = device::open_serial_link(board.port().string(), options);
  const ToolRun second = run_tool(PT_AIM_PATH, "--device " + board.port().string() + " --pulses 1500,1500", dir.path());
  EXPECT_EQ(second.exit_code, 4);
  EXPECT_NE(second.err.find("in use by another program"), std::string::npos) << second.err;
  EXPECT_EQ(second.err.find("baud"), std::string::npos) << second.err;
}

/// A board that answers as a script says: a pty whose other end prints the banner, answers V
/// as the firmware does and every other line with `reply(text)` (checksums added and checked).
class ScriptedBoard {
 public:
  explicit ScriptedBoard(std::function<std::string(const std::string&)> reply) : reply_(std::move(reply)) {
    char name[256];
    termios raw{};
    cfmakeraw(&raw);
    EXPECT_EQ(::openpty(&master_, &slave_, name, &raw, nullptr), 0);
    path_ = name;
    ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
    thread_ = std::thread([this] { run(); });
  }
  ~ScriptedBoard() {
    stop_ = true;
    thread_.join();
    ::close(slave_);
    ::close(master_);
  }
  const std::string& path() const { return path_; }

 private:
  void send(const std::string& text) {
    const std::string line = device::with_checksum(text) + "\n";
    if (::write(master_, line.data(), line.size()) < 0) return;
  }
  void run() {
    send("pantilt-fw 1.1.0 ready (? for help)");
    std::string pending;
    while (!stop_) {
      char c;
      if (::read(master_, &c, 1) != 1) {
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      if (c != '\n') {
        pending += c;
        continue;
      }
      std::string text;
      if (device::verify_checksum(pending, text)) send(text == "V" ? "ok V pantilt-fw 1.1.0" : reply_(text));
      pending.clear();
    }
  }
  std::function<std::string(const std::string&)> reply_;
  int master_ = -1;
  int slave_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

// The host checks every reply against what it commanded: a board that acknowledges other
// pulses, or reports pulses that are not pulses (nan, inf, 1e3, beyond 500..2500 us), or
// limits upside down, is a device error (exit 4), never "moved to pan nan us".
TEST(PtAimDevice, RepliesThatAreNotWhatWasCommandedExitFour) {
  testing::TempDir dir;
  const struct {
    const char* case_name;
    std::function<std::string(const std::string&)> reply;
    const char* message;
  } cases[] = {
      {"other pulses acknowledged",
       [](const std::string& t) { return t[0] == 'M' ? std::string("ok M 1600 1500") : "ok S 1600 1500 1600 1500 settled attached"; },
       "acknowledged other pulses than were sent (sent M 1500 1500, it answered 'ok M 1600 1500')"},
      {"nan and inf", [](const std::string& t) { return t[0] == 'M' ? "ok " + t : "ok S nan inf 1500 1500 settled attached"; },
       "a status reply that does not parse: 'ok S nan inf 1500 1500 settled attached' ('nan' is not a pulse of 500..2500 us)"},
      {"no servo pulse", [](const std::string& t) { return t[0] == 'M' ? "ok " + t : "ok S 99999 1500 99999 1500 settled attached"; },
       "('99999' is not a pulse of 500..2500 us)"},
      {"exponent", [](const std::string& t) { return t[0] == 'M' ? "ok " + t : "ok S 1.5e3 1500 1500 1500 settled attached"; },
       "('1.5e3' is not a pulse of 500..2500 us)"},
      {"settled elsewhere", [](const std::string& t) { return t[0] == 'M' ? "ok " + t : "ok S 1400 1500 1500 1500 settled attached"; },
       "a status reply that says settled away from its targets"},
      {"a state that is no state", [](const std::string& t) { return t[0] == 'M' ? "ok " + t : "ok S 1500 1500 1500 1500 done attached"; },
       "a status reply that does not parse"},
  };
  for (const auto& c : cases) {
    ScriptedBoard board(c.reply);
    // (The banner went out before pt_aim opened the port: it asks V after a short wait.)
    const ToolRun run =
        run_tool(PT_AIM_PATH, "--device " + board.path() + " --banner-timeout 0.2 --pulses 1500,1500", dir.path());
    EXPECT_EQ(run.exit_code, 4) << c.case_name << ": " << run.out << run.err;
    EXPECT_NE(run.err.find(c.message), std::string::npos) << c.case_name << ": " << run.err;
    EXPECT_EQ(run.out.find("moved"), std::string::npos) << c.case_name << ": " << run.out;
  }
  ScriptedBoard upside_down([](const std::string&) { return std::string("ok L 2400 600 600 2400"); });
  try {
    device::SerialOptions quick;
    quick.banner_timeout_s = 0.2;
    device::open_serial_link(upside_down.path(), quick)->limits();
    ADD_FAILURE() << "limits upside down accepted";
  } catch (const device::DeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("a limits reply with a minimum not below its maximum"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace pantilt
