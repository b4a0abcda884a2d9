// The protocol (protocol.h): line assembly, checksums, the commands, the settings' bytes.
// No heap, no printf (avr-libc's has no floating point): replies are built by appending.
#include "protocol.h"

namespace pantilt_fw {

namespace {

/// Appends to a fixed reply buffer, always terminated, silently truncating.
class Reply {
 public:
  Reply(char* buffer, size_t size) : buffer_(buffer), size_(size) { buffer_[0] = '\0'; }
  Reply& text(const char* s) {
    while (*s != '\0') put(*s++);
    return *this;
  }
  Reply& number(uint32_t value) {
    char digits[10];
    uint8_t n = 0;
    do {
      digits[n++] = char('0' + value % 10);
      value /= 10;
    } while (value != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }
  /// A pulse in half microseconds as microseconds: 3025 -> "1512.5", 3000 -> "1500".
  Reply& pulse(uint16_t half_us) {
    number(half_us / 2);
    if (half_us % 2 != 0) text(".5");
    return *this;
  }
  Reply& space() { return text(" "); }
  /// Ends the reply with "*HH", the CRC-8 of everything before the '*'.
  void finish() {
    const uint8_t crc = crc8(reinterpret_cast<const uint8_t*>(buffer_), length_);
    static const char hex[] = "0123456789ABCDEF";
    put('*');
    put(hex[crc >> 4]);
    put(hex[crc & 0xF]);
  }

 private:
  void put(char c) {
    if (length_ + 1 >= size_) return;
    buffer_[length_++] = c;
    buffer_[length_] = '\0';
  }
  char* buffer_;
  size_t size_;
  size_t length_ = 0;
};

void error(Reply& reply, Status status, const char* why) {
  reply.text("error:").number(status).space().text(why);
  reply.finish();
}

bool is_space(char c) { return c == ' ' || c == '\t'; }

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

/// Reads a pulse "1512", "1512.5" or "1512.0" (us) at *p as half microseconds; false for
/// anything else (a quarter step, a sign, no digits, more than 5 digits).
bool read_pulse(const char*& p, uint16_t& half_us) {
  while (is_space(*p)) ++p;
  uint32_t whole = 0;
  uint8_t digits = 0;
  while (*p >= '0' && *p <= '9') {
    whole = whole * 10 + uint32_t(*p - '0');
    ++p;
    if (++digits > 5) return false;
  }
  if (digits == 0) return false;
  uint32_t half = whole * 2;
  if (*p == '.') {
    ++p;
    if (*p == '5') {
      half += 1;
    } else if (*p != '0') {
      return false;
    }
    ++p;
    while (*p == '0') ++p;  // "1512.50"
  }
  if (*p != '\0' && !is_space(*p)) return false;
  if (half > 0xFFFF) return false;
  half_us = uint16_t(half);
  return true;
}

bool at_end(const char* p) {
  while (is_space(*p)) ++p;
  return *p == '\0';
}

void limits_reply(Reply& reply, const Settings& s) {
  reply.text("ok L ").pulse(s.min_half_us[kPan]).space().pulse(s.max_half_us[kPan]).space();
  reply.pulse(s.min_half_us[kTilt]).space().pulse(s.max_half_us[kTilt]);
  reply.finish();
}

uint16_t clamp(uint16_t value, uint16_t low, uint16_t high) { return value < low ? low : value > high ? high : value; }

void put16(uint8_t* bytes, uint16_t value) {
  bytes[0] = uint8_t(value & 0xFF);
  bytes[1] = uint8_t(value >> 8);
}

uint16_t get16(const uint8_t* bytes) { return uint16_t(bytes[0] | (uint16_t(bytes[1]) << 8)); }

bool valid(const Settings& s) {
  for (uint8_t j = 0; j < 2; ++j) {
    if (s.min_half_us[j] < kHardMinHalfUs || s.max_half_us[j] > kHardMaxHalfUs ||
        s.min_half_us[j] >= s.max_half_us[j]) {
      return false;
    }
  }
  return s.slew_half_us_per_frame <= kMaxSlewHalfUsPerFrame;
}

}  // namespace

uint8_t crc8(const uint8_t* data, size_t length) {
  uint8_t crc = 0;
  for (size_t i = 0; i < length; ++i) {
    crc ^= data[i];
    for (uint8_t bit = 0; bit < 8; ++bit) crc = (crc & 0x80) != 0 ? uint8_t((crc << 1) ^ 0x07) : uint8_t(crc << 1);
  }
  return crc;
}

Settings default_settings() {
  Settings s;
  s.min_half_us[kPan] = s.min_half_us[kTilt] = 1200;
  s.max_half_us[kPan] = s.max_half_us[kTilt] = 4800;
  s.slew_half_us_per_frame = 0;
  return s;
}

void encode_settings(const Settings& s, uint8_t bytes[kSettingsBytes]) {
  bytes[0] = kSettingsVersion;
  put16(bytes + 1, s.min_half_us[kPan]);
  put16(bytes + 3, s.max_half_us[kPan]);
  put16(bytes + 5, s.min_half_us[kTilt]);
  put16(bytes + 7, s.max_half_us[kTilt]);
  put16(bytes + 9, s.slew_half_us_per_frame);
  bytes[11] = crc8(bytes, 11);
}

bool decode_settings(const uint8_t bytes[kSettingsBytes], Settings& out) {
  if (bytes[0] != kSettingsVersion || crc8(bytes, 11) != bytes[11]) return false;
  Settings s;
  s.min_half_us[kPan] = get16(bytes + 1);
  s.max_half_us[kPan] = get16(bytes + 3);
  s.min_half_us[kTilt] = get16(bytes + 5);
  s.max_half_us[kTilt] = get16(bytes + 7);
  s.slew_half_us_per_frame = get16(bytes + 9);
  if (!valid(s)) return false;
  out = s;
  return true;
}

void init_state(State& state, const Settings& settings) {
  state.settings = settings;
  for (uint8_t j = 0; j < 2; ++j) {
    const uint16_t park = uint16_t((uint32_t(settings.min_half_us[j]) + settings.max_half_us[j]) / 2);
    state.target_half_us[j] = state.current_half_us[j] = park;
  }
  state.attached = true;
  state.settings_changed = false;
  state.hang_requested = false;
}

void step_frame(State& state) {
  const uint16_t slew = state.settings.slew_half_us_per_frame;
  for (uint8_t j = 0; j < 2; ++j) {
    // The target is within the limits (checked on entry); clamp anyway, whatever happened.
    const uint16_t target = clamp(state.target_half_us[j], state.settings.min_half_us[j], state.settings.max_half_us[j]);
    uint16_t& current = state.current_half_us[j];
    current = clamp(current, state.settings.min_half_us[j], state.settings.max_half_us[j]);
    if (slew == 0 || (current < target ? target - current : current - target) <= slew) {
      current = target;
    } else {
      current = current < target ? uint16_t(current + slew) : uint16_t(current - slew);
    }
  }
}

LineAssembler::Event LineAssembler::feed(char c) {
  if (c == '\r' || c == '\n') {
    const Event refusal = refusal_;
    const bool empty = !seen_;
    buffer_[length_] = '\0';
    length_ = 0;
    seen_ = false;
    // Empty lines are skipped; a gap before one (a CRLF's LF) still refuses the next line.
    if (empty) return kNone;
    refusal_ = kNone;
    return refusal != kNone ? refusal : kLine;
  }
  seen_ = true;
  if (refusal_ != kNone) return kNone;  // the rest of a refused line is dropped
  const unsigned char byte = static_cast<unsigned char>(c);
  if ((byte < 0x20 && c != '\t') || byte > 0x7E) {
    refusal_ = kBadByte;
  } else if (length_ == kLineMax) {
    refusal_ = kOverflow;
  } else {
    buffer_[length_++] = c;
  }
  return kNone;
}

void refusal_reply(LineAssembler::Event event, char* buffer, size_t size) {
  Reply reply(buffer, size);
  if (event == LineAssembler::kBadByte) {
    error(reply, kBadByte, "a byte outside printable ASCII in the line; nothing done");
  } else if (event == LineAssembler::kInputLost) {
    error(reply, kInputLost, "input lost (receive buffer full: wait for each reply); line dropped");
  } else {
    error(reply, kLineTooLong, "line too long (64 characters at most); nothing done");
  }
}

void banner(char* buffer, size_t size) {
  Reply reply(buffer, size);
  reply.text("pantilt-fw " PANTILT_FW_VERSION " ready (? for help)");
  reply.finish();
}

namespace {

/// The command word at p (up to a space or the end), upper-cased, is `word`.
bool is_word(const char* p, const char* word) {
  for (; *word != '\0'; ++p, ++word) {
    const char c = (*p >= 'a' && *p <= 'z') ? char(*p - 'a' + 'A') : *p;
    if (c != *word) return false;
  }
  return *p == '\0' || is_space(*p);
}

const char kHelp[] =
    "ok ? M PAN TILT (us, 0.5 steps) | S: PAN TILT TARGET_PAN TARGET_TILT settled|moving attached|detached | "
    "L [PMIN PMAX TMIN TMAX] | R [US_PER_FRAME] | A | D | V | HANG-WATCHDOG";

}  // namespace

void handle_line(State& state, const char* line, char* buffer, size_t size) {
  Reply reply(buffer, size);
  // The checksum suffix: the CRC-8 of the bytes before the '*'.
  size_t length = 0;
  while (line[length] != '\0') ++length;
  while (length > 0 && is_space(line[length - 1])) --length;
  size_t star = length;
  for (size_t i = 0; i < length; ++i) {
    if (line[i] == '*') {
      star = i;
      break;
    }
  }
  if (star < length) {
    if (star + 3 != length || hex_digit(line[star + 1]) < 0 || hex_digit(line[star + 2]) < 0) {
      return error(reply, kBadChecksum, "a checksum is *HH, two hex digits, at the end");
    }
    const int high = hex_digit(line[star + 1]);
    const int low = hex_digit(line[star + 2]);
    if (crc8(reinterpret_cast<const uint8_t*>(line), star) != uint8_t(high * 16 + low)) {
      return error(reply, kBadChecksum, "checksum mismatch; nothing done");
    }
  }
  // The command: one letter (either case), then its arguments, up to the '*'.
  char command_line[kLineMax + 1];
  size_t n = 0;
  for (; n < star && n < kLineMax; ++n) command_line[n] = line[n];
  command_line[n] = '\0';
  const char* p = command_line;
  while (is_space(*p)) ++p;
  if (*p == '\0') return error(reply, kUnknownCommand, "empty command");
  // Words first: help (also `?` and `H`, so a person typing h gets it), and the hang that
  // tests the watchdog, spelt out so that nobody resets the board by accident.
  static const char* const kWords[] = {"?", "H", "HELP", "HANG-WATCHDOG"};
  for (const char* word : kWords) {
    if (!is_word(p, word)) continue;
    for (const char* w = word; *w != '\0'; ++w) ++p;
    if (!at_end(p)) return error(reply, kBadArgument, "help and HANG-WATCHDOG take no arguments");
    if (word[0] == 'H' && word[1] == 'A') {
      state.hang_requested = true;
      reply.text("ok HANG-WATCHDOG (the watchdog resets the board)");
    } else {
      reply.text(kHelp);
    }
    return reply.finish();
  }
  const char command = (*p >= 'a' && *p <= 'z') ? char(*p - 'a' + 'A') : *p;
  ++p;
  if (*p != '\0' && !is_space(*p)) return error(reply, kUnknownCommand, "unknown command (? for help)");
  Settings& settings = state.settings;
  switch (command) {
    case 'M': {
      uint16_t pan = 0;
      uint16_t tilt = 0;
      if (!read_pulse(p, pan) || !read_pulse(p, tilt) || !at_end(p)) {
        return error(reply, kBadArgument, "M PAN_US TILT_US, in 0.5 us steps");
      }
      const uint16_t pulses[2] = {pan, tilt};
      for (uint8_t j = 0; j < 2; ++j) {
        if (pulses[j] < settings.min_half_us[j] || pulses[j] > settings.max_half_us[j]) {
          reply.text("error:").number(kOutOfLimits).space().text(j == kPan ? "pan " : "tilt ").pulse(pulses[j]);
          reply.text(" outside ").pulse(settings.min_half_us[j]).text("..").pulse(settings.max_half_us[j]);
          reply.text("; nothing done");
          return reply.finish();
        }
      }
      state.target_half_us[kPan] = pan;
      state.target_half_us[kTilt] = tilt;
      reply.text("ok M ").pulse(pan).space().pulse(tilt);
      return reply.finish();
    }
    case 'S': {
      if (!at_end(p)) return error(reply, kBadArgument, "S takes no arguments");
      const bool settled = state.current_half_us[kPan] == state.target_half_us[kPan] &&
                           state.current_half_us[kTilt] == state.target_half_us[kTilt];
      reply.text("ok S ").pulse(state.current_half_us[kPan]).space().pulse(state.current_half_us[kTilt]).space();
      reply.pulse(state.target_half_us[kPan]).space().pulse(state.target_half_us[kTilt]).space();
      reply.text(settled ? "settled " : "moving ").text(state.attached ? "attached" : "detached");
      return reply.finish();
    }
    case 'L': {
      if (at_end(p)) {
        limits_reply(reply, settings);
        return;
      }
      Settings next = settings;
      if (!read_pulse(p, next.min_half_us[kPan]) || !read_pulse(p, next.max_half_us[kPan]) ||
          !read_pulse(p, next.min_half_us[kTilt]) || !read_pulse(p, next.max_half_us[kTilt]) || !at_end(p)) {
        return error(reply, kBadArgument, "L PAN_MIN PAN_MAX TILT_MIN TILT_MAX, in 0.5 us steps");
      }
      if (!valid(next)) return error(reply, kBadLimits, "limits must satisfy 500 <= min < max <= 2500 us");
      settings = next;
      // The pulses in the new limits at once (the limits win over the slew rate).
      for (uint8_t j = 0; j < 2; ++j) {
        state.target_half_us[j] = clamp(state.target_half_us[j], settings.min_half_us[j], settings.max_half_us[j]);
        state.current_half_us[j] = clamp(state.current_half_us[j], settings.min_half_us[j], settings.max_half_us[j]);
      }
      state.settings_changed = true;
      limits_reply(reply, settings);
      return;
    }
    case 'R': {
      if (!at_end(p)) {
        uint16_t slew = 0;
        if (!read_pulse(p, slew) || !at_end(p)) return error(reply, kBadArgument, "R US_PER_FRAME, in 0.5 us steps");
        if (slew > kMaxSlewHalfUsPerFrame) return error(reply, kBadArgument, "R: at most 2000 us per frame (0: no limit)");
        settings.slew_half_us_per_frame = slew;
        state.settings_changed = true;
      }
      reply.text("ok R ").pulse(settings.slew_half_us_per_frame);
      return reply.finish();
    }
    case 'A':
    case 'D':
      if (!at_end(p)) return error(reply, kBadArgument, "A and D take no arguments");
      state.attached = command == 'A';
      reply.text(command == 'A' ? "ok A" : "ok D");
      return reply.finish();
    case 'V':
      if (!at_end(p)) return error(reply, kBadArgument, "V takes no arguments");
      reply.text("ok V pantilt-fw " PANTILT_FW_VERSION);
      return reply.finish();
    default:
      return error(reply, kUnknownCommand, "unknown command (? for help)");
  }
}

}  // namespace pantilt_fw
