// The real firmware ELF on a simulated ATmega328P (sim_board.hpp): the banner, every command
// and its reply, pulse widths equal to the command within the 0.5 us step, limits, the slew
// profile, garbage and bad checksums answered and never run, EEPROM limits across a reset,
// the watchdog after a hang, and 10,000 random lines without a pulse outside the limits.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>

#include "pantilt/fwsim/sim_board.hpp"
#include "pantilt/device/servo_link.hpp"
#include "protocol.h"

namespace pantilt::testing {
using fwsim::SimBoard;
namespace {

using pantilt::device::with_checksum;  // the host link's: the CRC-8 the firmware checks

/// A reply's text, its checksum checked.
std::string text_of(const std::string& reply) {
  const std::size_t star = reply.rfind('*');
  EXPECT_NE(star, std::string::npos) << reply;
  if (star == std::string::npos) return reply;
  EXPECT_EQ(with_checksum(reply.substr(0, star)), reply);
  return reply.substr(0, star);
}

class Firmware : public ::testing::Test {
 protected:
  Firmware() : board_(PT_FIRMWARE_ELF) {
    // The banner comes once the boot is over; nothing can be sent before (RXEN).
    banner_ = board_.read_line(500);
  }
  std::string run(const std::string& line) { return text_of(board_.command(with_checksum(line))); }
  /// The widths of the frames after the next `frames` frames, once settled: the last one.
  double width_after(int joint, int frames) {
    board_.take_widths(joint);
    board_.run_ms(20.0 * frames);
    const std::vector<double> widths = board_.take_widths(joint);
    return widths.empty() ? 0.0 : widths.back();
  }
  SimBoard board_;
  std::string banner_;
};

TEST_F(Firmware, BootsWithItsBannerAndParksAtTheMiddle) {
  EXPECT_EQ(text_of(banner_), "pantilt-fw " PANTILT_FW_VERSION " ready");
  EXPECT_EQ(run("V"), "ok V pantilt-fw " PANTILT_FW_VERSION);
  EXPECT_NEAR(width_after(0, 3), 1500.0, 0.25);
  EXPECT_NEAR(width_after(1, 1), 1500.0, 0.25);
}

TEST_F(Firmware, PulseWidthsEqualTheCommandToTheHalfMicrosecondStep) {
  for (const auto& [pan, tilt] : {std::pair{1512.5, 1000.0}, std::pair{600.0, 2400.0}, std::pair{2133.5, 987.5}}) {
    char line[64];
    std::snprintf(line, sizeof line, "M %g %g", pan, tilt);
    EXPECT_EQ(run(line), std::string("ok ") + line);
    // Edges are timed to an instruction (~0.06-0.3 us); the step is 0.5 us.
    EXPECT_NEAR(width_after(0, 3), pan, 0.25) << line;
    EXPECT_NEAR(width_after(1, 1), tilt, 0.25) << line;
  }
  EXPECT_EQ(run("S"), "ok S 2133.5 987.5 2133.5 987.5 settled attached");
}

TEST_F(Firmware, ANewWidthStartsWithTheNextFrameAndFramesAre20Ms) {
  board_.run_ms(45);
  board_.take_widths(0);
  run("M 1700 1500");
  board_.run_ms(100);
  const std::vector<double> widths = board_.take_widths(0);
  ASSERT_GE(widths.size(), 4u);
  // At most one frame at the old width (the one under way), then the new width on.
  EXPECT_NEAR(widths[0], widths[0] < 1600 ? 1500.0 : 1700.0, 0.25);
  for (std::size_t i = 1; i < widths.size(); ++i) EXPECT_NEAR(widths[i], 1700.0, 0.25) << i;
}

TEST_F(Firmware, LimitsRefuseMovesAndClampTheWidth) {
  EXPECT_EQ(run("M 2450 1500"), "error:3 pan 2450 outside 600..2400; nothing done");
  EXPECT_NEAR(width_after(0, 2), 1500.0, 0.25);
  EXPECT_EQ(run("M 2300 700"), "ok M 2300 700");
  EXPECT_EQ(run("L 1000 2000 800 2200"), "ok L 1000 2000 800 2200");
  EXPECT_NEAR(width_after(0, 3), 2000.0, 0.25);
  EXPECT_NEAR(width_after(1, 1), 800.0, 0.25);
  EXPECT_EQ(run("L 400 2000 800 2200").substr(0, 8), "error:6 ");
}

TEST_F(Firmware, TheSlewLimitSetsTheProfileFrameByFrame) {
  EXPECT_EQ(run("R 10"), "ok R 10");
  board_.run_ms(40);
  board_.take_widths(0);
  run("M 1535 1500");
  board_.run_ms(140);
  std::vector<double> widths = board_.take_widths(0);
  // The frame under way keeps its width; then +10 us a frame up to the target.
  widths.erase(widths.begin(), std::find_if(widths.begin(), widths.end(), [](double w) { return w > 1501; }));
  ASSERT_GE(widths.size(), 4u);
  const double expected[] = {1510, 1520, 1530, 1535};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(widths[std::size_t(i)], expected[i], 0.25) << i;
}

TEST_F(Firmware, GarbageOverlongLinesAndBadChecksumsAreAnsweredAndNeverRun) {
  EXPECT_EQ(text_of(board_.command("M 1700 1300*00")), "error:4 checksum mismatch; nothing done");
  EXPECT_EQ(text_of(board_.command(std::string(100, 'M'))).substr(0, 8), "error:5 ");
  EXPECT_EQ(text_of(board_.command("\x01\x02\xff\xfe")).substr(0, 8), "error:1 ");
  EXPECT_EQ(text_of(board_.command("M 1700")).substr(0, 8), "error:2 ");
  // CR, LF and CRLF all end a line.
  board_.send(with_checksum("V") + "\r");
  EXPECT_EQ(text_of(board_.read_line()), "ok V pantilt-fw " PANTILT_FW_VERSION);
  board_.send(with_checksum("V") + "\r\n");
  EXPECT_EQ(text_of(board_.read_line()), "ok V pantilt-fw " PANTILT_FW_VERSION);
  EXPECT_EQ(board_.read_line(30), "");  // no second reply for the CRLF
  EXPECT_NEAR(width_after(0, 3), 1500.0, 0.25);
}

TEST_F(Firmware, DetachHoldsThePinsLowAndAttachResumes) {
  EXPECT_EQ(run("D"), "ok D");
  board_.run_ms(10);
  board_.take_widths(0);
  board_.run_ms(60);
  EXPECT_TRUE(board_.take_widths(0).empty());
  EXPECT_FALSE(board_.level(0));
  EXPECT_EQ(run("A"), "ok A");
  EXPECT_NEAR(width_after(0, 3), 1500.0, 0.25);
}

TEST_F(Firmware, LimitsSurviveAResetAndTheBannerComesAgain) {
  EXPECT_EQ(run("L 1000 2000 800 2200"), "ok L 1000 2000 800 2200");
  board_.run_ms(100);  // the EEPROM write
  board_.reset();
  EXPECT_EQ(text_of(board_.read_line(500)), "pantilt-fw " PANTILT_FW_VERSION " ready");
  EXPECT_EQ(run("L"), "ok L 1000 2000 800 2200");
  EXPECT_NEAR(width_after(0, 3), 1500.0, 0.25);  // parked at the middle of the new limits
}

TEST_F(Firmware, TheWatchdogResetsAHungBoard) {
  EXPECT_EQ(run("H"), "ok H (the watchdog resets the board)");
  const double hung_at = board_.now_ms();
  EXPECT_EQ(text_of(board_.read_line(1000)), "pantilt-fw " PANTILT_FW_VERSION " ready");
  EXPECT_LT(board_.now_ms() - hung_at, 600.0);
  EXPECT_EQ(run("V"), "ok V pantilt-fw " PANTILT_FW_VERSION);
}

TEST_F(Firmware, RandomLinesNeverTakeAPulseOutsideTheLimits) {
  std::mt19937 rng(7);
  run("L 900 2100 1000 2000");
  board_.take_widths(0);
  board_.take_widths(1);
  int replies = 0;
  for (int i = 0; i < 10000; ++i) {
    std::string line;
    switch (rng() % 4) {
      case 0: line = "M " + std::to_string(500 + rng() % 2000) + " " + std::to_string(500 + rng() % 2000); break;
      case 1: line = "R " + std::to_string(rng() % 50); break;
      case 2: line = std::string(1, "MSLRADV"[rng() % 7]) + " " + std::to_string(rng() % 3000); break;
      default:
        for (int k = 0; k < int(rng() % 20); ++k) line += char(32 + rng() % 95);
    }
    if (rng() % 2 == 0) line = with_checksum(line);
    const std::size_t first = line.find_first_not_of(' ');
    if (first != std::string::npos && (line[first] == 'H' || line[first] == 'h')) continue;  // its own test
    const std::string reply = board_.command(line, 50);
    // One reply per line (a line of spaces too: error:1); an empty line is skipped.
    if (line.empty()) {
      EXPECT_EQ(reply, "");
    } else {
      EXPECT_NE(reply, "") << line;
      ++replies;
    }
  }
  board_.run_ms(100);
  EXPECT_GT(replies, 9500);
  for (int joint = 0; joint < 2; ++joint) {
    const std::vector<double> widths = board_.take_widths(joint);
    ASSERT_GT(widths.size(), 50u);
    const double low = joint == 0 ? 900 : 1000;
    const double high = joint == 0 ? 2100 : 2000;
    for (const double w : widths) {
      EXPECT_GE(w, low - 0.25);
      EXPECT_LE(w, high + 0.25);
    }
  }
}

}  // namespace
}  // namespace pantilt::testing
