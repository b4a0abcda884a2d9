// libFuzzer target: any bytes through the firmware's line assembly and command logic, as the
// serial port would deliver them. Aborts when a reply is not one line with a valid checksum,
// or a pulse, target or limit leaves the servos' hard range or the limits in force.
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "protocol.h"

using namespace pantilt_fw;

namespace {

void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "invariant broken: %s\n", what);
    std::abort();
  }
}

void check_reply(const char* reply) {
  const size_t length = std::strlen(reply);
  check(length >= 3 && reply[length - 3] == '*', "reply ends in *HH");
  check(std::strchr(reply, '\n') == nullptr && std::strchr(reply, '\r') == nullptr, "one line");
  char expected[3];
  std::snprintf(expected, sizeof expected, "%02X", crc8(reinterpret_cast<const uint8_t*>(reply), length - 3));
  check(std::strncmp(reply + length - 2, expected, 2) == 0, "reply checksum");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  State state{};
  init_state(state, default_settings());
  LineAssembler assembler;
  char reply[kReplyMax];
  for (size_t i = 0; i < size; ++i) {
    const LineAssembler::Event event = assembler.feed(char(data[i]));
    if (event == LineAssembler::kLine) {
      handle_line(state, assembler.line(), reply, sizeof reply);
      check_reply(reply);
    } else if (event != LineAssembler::kNone) {
      refusal_reply(event, reply, sizeof reply);
      check_reply(reply);
    }
    if (data[i] == '*') assembler.mark_gap();  // gaps at places the input chooses
    if (data[i] == '\n') step_frame(state);
    for (int j = 0; j < 2; ++j) {
      check(state.settings.min_half_us[j] >= kHardMinHalfUs && state.settings.max_half_us[j] <= kHardMaxHalfUs, "hard range");
      check(state.target_half_us[j] >= state.settings.min_half_us[j] &&
                state.target_half_us[j] <= state.settings.max_half_us[j], "target within the limits");
      check(state.current_half_us[j] >= state.settings.min_half_us[j] &&
                state.current_half_us[j] <= state.settings.max_half_us[j], "pulse within the limits");
    }
  }
  return 0;
}
