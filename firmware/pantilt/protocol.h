// The firmware's line protocol and command logic (docs/protocol.md), in plain C++ without
// Arduino headers: the sketch, the host tests and the fuzzer compile this same file.
// Pulses are held in half microseconds (the Timer1 tick at prescaler 8, 16 MHz).
#ifndef PANTILT_FIRMWARE_PROTOCOL_H
#define PANTILT_FIRMWARE_PROTOCOL_H

#include <stddef.h>
#include <stdint.h>

namespace pantilt_fw {

#define PANTILT_FW_VERSION "1.1.0"

constexpr uint8_t kLineMax = 64;                   // characters of a line, without its end
constexpr uint16_t kHardMinHalfUs = 1000;          // 500 us: no hobby servo goes further
constexpr uint16_t kHardMaxHalfUs = 5000;          // 2500 us
constexpr uint16_t kMaxSlewHalfUsPerFrame = 4000;  // 2000 us per 20 ms frame

/// Every reply's status; `error:N` carries the number (docs/protocol.md has the table).
enum Status : uint8_t {
  kOk = 0,
  kUnknownCommand = 1,
  kBadArgument = 2,
  kOutOfLimits = 3,
  kBadChecksum = 4,
  kLineTooLong = 5,
  kBadLimits = 6,
  kBadByte = 7,    // a byte outside printable ASCII (NUL, control, 8-bit) in the line
  kInputLost = 8,  // the receive buffer overflowed: bytes of this line may be missing
};

enum Joint : uint8_t { kPan = 0, kTilt = 1 };

struct Settings {
  uint16_t min_half_us[2];
  uint16_t max_half_us[2];
  uint16_t slew_half_us_per_frame;  // 0: no limit
};

/// The defaults: 600-2400 us on both, no slew limit.
Settings default_settings();

/// Settings in EEPROM: version byte, the five values little-endian, CRC-8 of the ten bytes
/// before it. decode_settings is false (and leaves `out` alone) when the version, the CRC or
/// a value's range does not hold.
constexpr uint8_t kSettingsVersion = 1;
constexpr size_t kSettingsBytes = 12;
void encode_settings(const Settings& settings, uint8_t bytes[kSettingsBytes]);
bool decode_settings(const uint8_t bytes[kSettingsBytes], Settings& out);

/// CRC-8, polynomial 0x07, initial value 0 (CRC-8/SMBUS): the lines' checksum and the
/// settings'.
uint8_t crc8(const uint8_t* data, size_t length);

struct State {
  Settings settings;
  uint16_t target_half_us[2];
  uint16_t current_half_us[2];
  bool attached;
  bool settings_changed;  // the sketch saves them to EEPROM and clears this
  bool hang_requested;    // `HANG-WATCHDOG`: the sketch stops feeding the watchdog
};

/// Parked at the middle of each joint's limits, outputs attached.
void init_state(State& state, const Settings& settings);

/// One 20 ms frame: each current pulse moves towards its target by at most the slew rate.
void step_frame(State& state);

/// Character-at-a-time line assembly with a fixed buffer. CR, LF or CRLF end a line; empty
/// lines are skipped. A line is refused whole (discarded to its end, then reported) when it
/// is longer than kLineMax (kOverflow), holds a byte outside printable ASCII other than a tab
/// (kBadByte: a NUL cannot cut it short), or spans a gap in the input (kInputLost).
class LineAssembler {
 public:
  enum Event : uint8_t { kNone, kLine, kOverflow, kBadByte, kInputLost };
  Event feed(char c);
  /// Bytes may have been lost after the last one fed (the receive buffer was full): the line
  /// under way, or the next one when none is, is refused.
  void mark_gap() { refusal_ = kInputLost; }
  const char* line() const { return buffer_; }

 private:
  char buffer_[kLineMax + 1] = {0};
  uint8_t length_ = 0;
  bool seen_ = false;      // a byte other than a line end came since the last line end
  Event refusal_ = kNone;  // kNone while the line is good
};

/// Runs one line and writes its one reply line (without the line end, with its `*HH`
/// checksum) into `reply`. A line may end in `*HH`, the CRC-8 of the bytes before the `*`
/// in two hex digits; when it does, a mismatch is error 4 and nothing runs.
void handle_line(State& state, const char* line, char* reply, size_t reply_size);

/// The reply to a line the assembler refused (its kOverflow, kBadByte or kInputLost: errors
/// 5, 7 and 8), with its checksum.
void refusal_reply(LineAssembler::Event event, char* reply, size_t reply_size);

/// The boot banner line, with its checksum: "pantilt-fw 1.1.0 ready (? for help)".
void banner(char* reply, size_t reply_size);

/// Replies fit in this (the help line is the longest).
constexpr size_t kReplyMax = 192;

}  // namespace pantilt_fw

#endif  // PANTILT_FIRMWARE_PROTOCOL_H
