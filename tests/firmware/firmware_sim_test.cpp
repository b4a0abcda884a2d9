// The real firmware ELF on a simulated ATmega328P (sim_board.hpp): the banner, every command
// and its reply, pulse widths equal to the command within the 0.5 us step, limits, the slew
// profile, garbage and bad checksums answered and never run, EEPROM limits across a reset,
// the watchdog after a hang, and 10,000 random lines without a pulse outside the limits; a
// flood of lines faster than the replies go out never resets the board, and every line the
// full receive buffer cut is reported; detach and attach never cut a pulse short.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <sstream>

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
  EXPECT_EQ(text_of(banner_), "pantilt-fw " PANTILT_FW_VERSION " ready (? for help)");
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
  EXPECT_EQ(text_of(board_.command("\x01\x02\xff\xfe")).substr(0, 8), "error:7 ");
  EXPECT_EQ(text_of(board_.command(std::string("M 1610 1610\0*00", 16))).substr(0, 8), "error:7 ");
  EXPECT_EQ(text_of(board_.command("#")).substr(0, 8), "error:1 ");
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
  EXPECT_EQ(text_of(board_.read_line(500)), "pantilt-fw " PANTILT_FW_VERSION " ready (? for help)");
  EXPECT_EQ(run("L"), "ok L 1000 2000 800 2200");
  EXPECT_NEAR(width_after(0, 3), 1500.0, 0.25);  // parked at the middle of the new limits
}

TEST_F(Firmware, TheWatchdogResetsAHungBoard) {
  EXPECT_EQ(run("HANG-WATCHDOG"), "ok HANG-WATCHDOG (the watchdog resets the board)");
  const double hung_at = board_.now_ms();
  EXPECT_EQ(text_of(board_.read_line(1000)), "pantilt-fw " PANTILT_FW_VERSION " ready (? for help)");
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

/// The reply lines of `output`, their checksums checked.
std::vector<std::string> reply_lines(const std::string& output) {
  std::vector<std::string> lines;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) lines.push_back(text_of(line));
  return lines;
}

// 2,000 S lines in one go: each reply takes 20 times as long to send as its line to arrive, so
// the receive buffer overflows again and again. The board never resets (the banner does not
// come again, the pulses do not jump to park) and no pulse leaves the limits; each overflow
// is answered error:8, so a person pasting lines sees that some were dropped, and no line
// spliced from two ("SS": error:1) runs.
TEST_F(Firmware, AFloodOfLinesNeverResetsTheBoardAndTheLinesItLostAreReported) {
  EXPECT_EQ(run("L 1000 2000 900 2100"), "ok L 1000 2000 900 2100");
  EXPECT_EQ(run("M 1900 2000"), "ok M 1900 2000");
  board_.run_ms(100);
  board_.take_widths(0);
  board_.take_widths(1);
  std::string flood;
  for (int i = 0; i < 2000; ++i) flood += "S\n";
  board_.send(flood);
  board_.run_ms(3000);
  int status = 0;
  int lost = 0;
  for (const std::string& line : reply_lines(board_.take_output())) {
    if (line == "ok S 1900 2000 1900 2000 settled attached") {
      ++status;
    } else {
      EXPECT_EQ(line.rfind("error:8 input lost", 0), 0u) << line;  // a merged "SS" would be error:1
      ++lost;
    }
  }
  EXPECT_GT(status, 20);
  EXPECT_GT(lost, 0);
  std::printf("2000 S lines at once: %d answered, %d overflows reported (error:8)\n", status, lost);
  for (int joint = 0; joint < 2; ++joint) {
    const std::vector<double> widths = board_.take_widths(joint);
    EXPECT_GT(widths.size(), 140u);  // 3 s of 20 ms frames: no reset stopped them
    for (const double w : widths) EXPECT_NEAR(w, joint == 0 ? 1900.0 : 2000.0, 0.25);
  }
  EXPECT_EQ(run("S"), "ok S 1900 2000 1900 2000 settled attached");
}

// 50 different moves pasted at once: every one that ran is one that was sent (none was spliced
// from two), and when fewer than 50 ran, the board said that lines were lost.
TEST_F(Firmware, PastedMovesEitherRunWholeOrAreReportedLost) {
  std::string paste;
  for (int i = 0; i < 50; ++i) paste += "M " + std::to_string(1500 + i) + " " + std::to_string(1600 + i) + "\n";
  board_.send(paste);
  board_.run_ms(1500);
  int moved = 0;
  int lost = 0;
  std::string last;
  for (const std::string& line : reply_lines(board_.take_output())) {
    if (line.rfind("ok M ", 0) == 0) {
      int pan = 0;
      int tilt = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "ok M %d %d", &pan, &tilt), 2) << line;
      EXPECT_EQ(tilt - pan, 100) << line;
      EXPECT_TRUE(pan >= 1500 && pan < 1550) << line;
      ++moved;
      last = line.substr(5);
    } else {
      EXPECT_EQ(line.rfind("error:8 input lost", 0), 0u) << line;
      ++lost;
    }
  }
  EXPECT_TRUE(moved == 50 || lost > 0) << moved << " moves ran and no line was reported lost";
  std::printf("50 pasted moves: %d ran whole, %d overflows reported (error:8)\n", moved, lost);
  EXPECT_EQ(run("S").substr(0, 5 + last.size()), "ok S " + last);
}

// Detaching or attaching mid-pulse would cut it short (a runt below the limits); the board
// switches only between pulses.
TEST_F(Firmware, DetachAndAttachNeverCutAPulseShort) {
  std::mt19937 rng(3);
  board_.take_widths(0);
  board_.take_widths(1);
  for (int i = 0; i < 20; ++i) {
    board_.run_ms(double(rng() % 2000) / 100.0);
    EXPECT_EQ(run("D"), "ok D");
    board_.run_ms(double(rng() % 4000) / 100.0);
    EXPECT_EQ(run("A"), "ok A");
  }
  board_.run_ms(60);
  for (int joint = 0; joint < 2; ++joint) {
    const std::vector<double> widths = board_.take_widths(joint);
    EXPECT_GT(widths.size(), 10u);
    for (const double w : widths) EXPECT_NEAR(w, 1500.0, 0.25) << "joint " << joint;
  }
}

}  // namespace
}  // namespace pantilt::testing
