// The firmware's protocol and command logic (firmware/pantilt/protocol.cpp) on the host:
// every command and reply, the checksums, line assembly (CR, LF, CRLF, overflow, bytes
// outside printable ASCII, gaps in the input), help, the
// settings' bytes, and over 10,000 random lines (valid and invalid) no pulse leaves the
// limits.
#include "pantilt/device/servo_link.hpp"
#include "protocol.h"

#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

namespace pantilt_fw {
namespace {

using pantilt::device::with_checksum;  // the host link's: the CRC-8 the firmware checks

/// The reply's text without its checksum; fails the test when the checksum is wrong.
std::string run(State& state, const std::string& line) {
  char reply[kReplyMax];
  handle_line(state, line.c_str(), reply, sizeof reply);
  const std::string r = reply;
  const std::size_t star = r.rfind('*');
  EXPECT_NE(star, std::string::npos) << r;
  EXPECT_EQ(with_checksum(r.substr(0, star)), r) << "the reply's checksum";
  return r.substr(0, star);
}

class Protocol : public ::testing::Test {
 protected:
  Protocol() { init_state(state_, default_settings()); }
  State state_{};
};

TEST_F(Protocol, TheBannerAndVersion) {
  char line[64];
  banner(line, sizeof line);
  EXPECT_EQ(std::string(line), with_checksum("pantilt-fw " PANTILT_FW_VERSION " ready (? for help)"));
  EXPECT_EQ(run(state_, "V"), "ok V pantilt-fw " PANTILT_FW_VERSION);
}

TEST_F(Protocol, ParksInTheMiddleAndMovesInHalfMicrosecondSteps) {
  EXPECT_EQ(run(state_, "S"), "ok S 1500 1500 1500 1500 settled attached");
  EXPECT_EQ(run(state_, "M 1512.5 1400"), "ok M 1512.5 1400");
  EXPECT_EQ(state_.target_half_us[kPan], 3025);
  EXPECT_EQ(run(state_, "S"), "ok S 1500 1500 1512.5 1400 moving attached");
  step_frame(state_);
  EXPECT_EQ(run(state_, "s"), "ok S 1512.5 1400 1512.5 1400 settled attached");
  EXPECT_EQ(run(state_, with_checksum("M 1600.0 1700.50")), "ok M 1600 1700.5");
}

TEST_F(Protocol, MovesOutsideTheLimitsAreRefusedAndNothingMoves) {
  EXPECT_EQ(run(state_, "M 2450 1500"), "error:3 pan 2450 outside 600..2400; nothing done");
  EXPECT_EQ(run(state_, "M 1500 599.5"), "error:3 tilt 599.5 outside 600..2400; nothing done");
  EXPECT_EQ(state_.target_half_us[kPan], 3000);
  EXPECT_EQ(state_.target_half_us[kTilt], 3000);
}

TEST_F(Protocol, BadArgumentsAndUnknownCommands) {
  for (const char* line : {"M 1500", "M 1500 1500 1500", "M 1500.25 1500", "M -1500 1500", "M 1500x 1500", "M abc",
                           "M 123456 1500", "S now", "R 1.2", "L 600 2400 600"}) {
    EXPECT_EQ(run(state_, line).rfind("error:2 ", 0), 0u) << line;
  }
  // (handle_line gets a line the assembler passed: printable; bytes outside are its test.)
  for (const char* line : {"X", "MOVE 1500 1500", "?x", "HELPME", "#"}) {
    EXPECT_EQ(run(state_, line).rfind("error:1 ", 0), 0u) << line;
  }
  EXPECT_EQ(state_.target_half_us[kPan], 3000);
}

TEST_F(Protocol, ChecksumsAreVerifiedAndAWrongOneRunsNothing) {
  const std::string good = with_checksum("M 1700 1300");
  std::string bad = good;
  bad[bad.size() - 1] = bad[bad.size() - 1] == '0' ? '1' : '0';
  EXPECT_EQ(run(state_, bad), "error:4 checksum mismatch; nothing done");
  EXPECT_EQ(run(state_, "M 1700 1300*G1"), "error:4 a checksum is *HH, two hex digits, at the end");
  EXPECT_EQ(run(state_, "M 1700 1300*1"), "error:4 a checksum is *HH, two hex digits, at the end");
  EXPECT_EQ(state_.target_half_us[kPan], 3000);
  EXPECT_EQ(run(state_, good), "ok M 1700 1300");
  // A flipped byte anywhere in the line is caught (CRC-8 finds every single-bit error).
  for (std::size_t i = 0; i + 3 < good.size(); ++i) {
    for (int bit = 0; bit < 8; ++bit) {
      std::string corrupted = good;
      corrupted[i] = char(corrupted[i] ^ (1 << bit));
      if (corrupted[i] == '*' || corrupted[i] == '\0') continue;
      State fresh{};
      init_state(fresh, default_settings());
      run(fresh, corrupted);
      EXPECT_EQ(fresh.target_half_us[kPan], 3000) << i << " " << bit;
    }
  }
}

TEST_F(Protocol, LimitsAreSetCheckedAndClampTheTarget) {
  EXPECT_EQ(run(state_, "L"), "ok L 600 2400 600 2400");
  EXPECT_EQ(run(state_, "M 2300 700"), "ok M 2300 700");
  EXPECT_EQ(run(state_, "L 1000 2000 800 2200.5"), "ok L 1000 2000 800 2200.5");
  EXPECT_TRUE(state_.settings_changed);
  EXPECT_EQ(state_.target_half_us[kPan], 4000);  // clamped to the new maximum
  EXPECT_EQ(state_.target_half_us[kTilt], 1600);
  for (const char* line : {"L 400 2000 800 2200", "L 1000 2600 800 2200", "L 2000 1000 800 2200", "L 1000 1000 800 2200"}) {
    EXPECT_EQ(run(state_, line).rfind("error:6 ", 0), 0u) << line;
  }
  EXPECT_EQ(run(state_, "L"), "ok L 1000 2000 800 2200.5");
}

TEST_F(Protocol, TheSlewLimitMovesAtMostItsRatePerFrame) {
  EXPECT_EQ(run(state_, "R 10"), "ok R 10");
  EXPECT_EQ(run(state_, "R"), "ok R 10");
  EXPECT_EQ(run(state_, "R 2000.5").rfind("error:2 ", 0), 0u);
  run(state_, "M 1535 1480");
  int frames = 0;
  std::vector<uint16_t> pan;
  while (state_.current_half_us[kPan] != state_.target_half_us[kPan] || state_.current_half_us[kTilt] != state_.target_half_us[kTilt]) {
    step_frame(state_);
    pan.push_back(state_.current_half_us[kPan]);
    ++frames;
  }
  EXPECT_EQ(frames, 4);  // 35 us at 10 us per frame
  EXPECT_EQ(pan, (std::vector<uint16_t>{3020, 3040, 3060, 3070}));
  EXPECT_EQ(state_.current_half_us[kTilt], 2960);
}

TEST_F(Protocol, AttachDetachHelpAndHang) {
  EXPECT_EQ(run(state_, "D"), "ok D");
  EXPECT_FALSE(state_.attached);
  EXPECT_EQ(run(state_, "S"), "ok S 1500 1500 1500 1500 settled detached");
  EXPECT_EQ(run(state_, "A"), "ok A");
  EXPECT_TRUE(state_.attached);
  // The hang that tests the watchdog is spelt out; h, H, ? and help give the help line.
  for (const char* help : {"?", "h", "H", "help", "HELP", " ? "}) {
    EXPECT_EQ(run(state_, help).rfind("ok ? M PAN TILT (us, 0.5 steps) | S: PAN TILT TARGET_PAN TARGET_TILT", 0), 0u)
        << help;
  }
  EXPECT_FALSE(state_.hang_requested);
  EXPECT_EQ(run(state_, "H 1"), "error:2 help and HANG-WATCHDOG take no arguments");
  EXPECT_EQ(run(state_, "HANG"), "error:1 unknown command (? for help)");
  EXPECT_EQ(run(state_, "Hx"), "error:1 unknown command (? for help)");
  EXPECT_FALSE(state_.hang_requested);
  EXPECT_EQ(run(state_, "hang-watchdog"), "ok HANG-WATCHDOG (the watchdog resets the board)");
  EXPECT_TRUE(state_.hang_requested);
}

/// The assembler's events for `bytes` (a '|' marks a gap: mark_gap() after the byte before).
std::vector<std::string> assemble(LineAssembler& a, const std::string& bytes) {
  std::vector<std::string> events;
  for (const char c : bytes) {
    if (c == '|') {
      a.mark_gap();
      continue;
    }
    switch (a.feed(c)) {
      case LineAssembler::kLine: events.push_back(a.line()); break;
      case LineAssembler::kOverflow: events.push_back("<overflow>"); break;
      case LineAssembler::kBadByte: events.push_back("<bad byte>"); break;
      case LineAssembler::kInputLost: events.push_back("<input lost>"); break;
      case LineAssembler::kNone: break;
    }
  }
  return events;
}

TEST(LineAssembler, CrLfCrlfAndOverflow) {
  LineAssembler a;
  using Lines = std::vector<std::string>;
  EXPECT_EQ(assemble(a, "S\rV\nM 1 2\r\n\r\n"), (Lines{"S", "V", "M 1 2"}));
  EXPECT_EQ(assemble(a, std::string(64, 'x') + "\n"), (Lines{std::string(64, 'x')}));
  EXPECT_EQ(assemble(a, std::string(65, 'M') + " 1500 1500\nS\n"), (Lines{"<overflow>", "S"}));
  char reply[kReplyMax];
  refusal_reply(LineAssembler::kOverflow, reply, sizeof reply);
  EXPECT_EQ(std::string(reply).rfind("error:5 ", 0), 0u);
}

// A NUL (or any byte outside printable ASCII but a tab) refuses its whole line: it cannot end
// the line early and leave a checksum or garbage behind.
TEST(LineAssembler, ALineWithAByteOutsidePrintableAsciiIsRefusedWhole) {
  LineAssembler a;
  using Lines = std::vector<std::string>;
  EXPECT_EQ(assemble(a, std::string("M 1610 1610\0*00\nS\n", 18)), (Lines{"<bad byte>", "S"}));
  EXPECT_EQ(assemble(a, std::string("M 1600 1600\0XYZ\n", 17)), (Lines{"<bad byte>"}));
  for (const char c : {'\x01', '\x1b', '\x7f', '\x80', '\xff'}) {
    EXPECT_EQ(assemble(a, std::string("M 1600 ") + c + "1600\n"), (Lines{"<bad byte>"})) << int(c);
  }
  EXPECT_EQ(assemble(a, "M\t1600\t1600\n"), (Lines{"M\t1600\t1600"}));
  char reply[kReplyMax];
  refusal_reply(LineAssembler::kBadByte, reply, sizeof reply);
  EXPECT_EQ(std::string(reply).rfind("error:7 a byte outside printable ASCII in the line; nothing done*", 0), 0u);
}

// A gap (bytes lost after a full receive buffer) refuses the line it falls in, or the next
// line when it falls between two.
TEST(LineAssembler, AGapInTheInputRefusesTheLineItFallsIn) {
  LineAssembler a;
  using Lines = std::vector<std::string>;
  EXPECT_EQ(assemble(a, "M 19|00 2000\nS\n"), (Lines{"<input lost>", "S"}));
  EXPECT_EQ(assemble(a, "S\n|M 1900 2000\nV\n"), (Lines{"S", "<input lost>", "V"}));
  EXPECT_EQ(assemble(a, "S\r|\nM 1900 2000\r\nV\n"), (Lines{"S", "<input lost>", "V"}));  // CRLF's LF after the gap
  char reply[kReplyMax];
  refusal_reply(LineAssembler::kInputLost, reply, sizeof reply);
  EXPECT_EQ(std::string(reply).rfind("error:8 input lost", 0), 0u);
}

TEST(Settings, RoundTripAndCorruptionFallsBackToDefaults) {
  Settings s = default_settings();
  s.min_half_us[kTilt] = 1700;
  s.slew_half_us_per_frame = 20;
  uint8_t bytes[kSettingsBytes];
  encode_settings(s, bytes);
  Settings out = default_settings();
  ASSERT_TRUE(decode_settings(bytes, out));
  EXPECT_EQ(out.min_half_us[kTilt], 1700);
  EXPECT_EQ(out.slew_half_us_per_frame, 20);
  for (std::size_t i = 0; i < kSettingsBytes; ++i) {
    uint8_t corrupted[kSettingsBytes];
    std::copy(bytes, bytes + kSettingsBytes, corrupted);
    corrupted[i] ^= 0x10;
    Settings untouched = default_settings();
    EXPECT_FALSE(decode_settings(corrupted, untouched)) << i;
    EXPECT_EQ(untouched.min_half_us[kTilt], default_settings().min_half_us[kTilt]);
  }
  uint8_t blank[kSettingsBytes];
  std::fill(blank, blank + kSettingsBytes, 0xFF);  // a new board's EEPROM
  EXPECT_FALSE(decode_settings(blank, out));
}

TEST(RandomLines, TenThousandNeverTakeAPulseOutsideTheLimits) {
  std::mt19937 rng(2026);
  State state{};
  init_state(state, default_settings());
  const char* commands[] = {"M", "S", "L", "R", "A", "D", "V", "m", "X", ""};
  int accepted_moves = 0;
  for (int i = 0; i < 10000; ++i) {
    std::string line = commands[rng() % 10];
    const int arguments = int(rng() % 5);
    for (int a = 0; a < arguments; ++a) {
      line += ' ';
      switch (rng() % 4) {
        case 0: line += std::to_string(rng() % 3000); break;
        case 1: line += std::to_string(rng() % 3000) + (rng() % 2 ? ".5" : ".25"); break;
        case 2: line += std::to_string(int(rng() % 200) - 100); break;
        default:
          for (int k = 0; k < int(rng() % 6); ++k) line += char(rng() % 256);
      }
    }
    if (rng() % 3 == 0) {
      // A well-formed move anywhere in the servos' hard range, inside the limits or not.
      const auto pulse = [&rng] { return std::to_string(500 + rng() % 2000) + (rng() % 2 ? ".5" : ""); };
      line = "M " + pulse() + " " + pulse();
    }
    if (rng() % 3 == 0) line = with_checksum(line);
    if (rng() % 10 == 0 && !line.empty()) line[rng() % line.size()] = char(rng() % 256);
    // The line as the assembler hands it over: no line end inside, at most 64 characters.
    std::string clean;
    for (const char c : line) {
      if (c != '\r' && c != '\n' && c != '\0') clean += c;
    }
    clean = clean.substr(0, kLineMax);
    char reply[kReplyMax];
    handle_line(state, clean.c_str(), reply, sizeof reply);
    accepted_moves += std::string(reply).rfind("ok M", 0) == 0;
    state.hang_requested = false;
    for (int f = 0; f < int(rng() % 3); ++f) step_frame(state);
    for (int j = 0; j < 2; ++j) {
      ASSERT_GE(state.current_half_us[j], state.settings.min_half_us[j]) << clean;
      ASSERT_LE(state.current_half_us[j], state.settings.max_half_us[j]) << clean;
      ASSERT_GE(state.settings.min_half_us[j], kHardMinHalfUs);
      ASSERT_LE(state.settings.max_half_us[j], kHardMaxHalfUs);
    }
  }
  EXPECT_GT(accepted_moves, 100);  // the test did move the servos
}

}  // namespace
}  // namespace pantilt_fw
