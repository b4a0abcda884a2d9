// The firmware on the simulated board (tests/firmware/sim_board.hpp): command round trips in
// simulated time against the serial line's own limit, (bytes sent + bytes received) x 10 /
// 115200 baud. (simavr times a byte as 11 bits, 93.5 us, where hardware takes 86.8 us: a
// ratio of 1.1 is the line itself.) Flash and RAM use are printed by the firmware build.
//
//   build/release/bench/bench_firmware [commands=200]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "pantilt/fwsim/sim_board.hpp"
#include "pantilt/device/servo_link.hpp"
#include "protocol.h"

namespace {

using pantilt::device::with_checksum;  // the host link's: the CRC-8 the firmware checks

}  // namespace

int main(int argc, char** argv) {
  const int commands = argc > 1 ? std::max(10, std::atoi(argv[1])) : 200;
  pantilt::fwsim::SimBoard board(PT_FIRMWARE_ELF);
  board.read_line(500);
  std::printf("Round trips on the simulated board, median of %d (simulated time):\n\n"
              "| command | bytes out + in | us | line limit us | ratio |\n|---|---|---|---|---|\n", commands);
  for (const std::string& text : {std::string("M 1512.5 1487"), std::string("S"), std::string("V")}) {
    std::vector<double> times;
    std::size_t bytes = 0;
    for (int i = 0; i < commands; ++i) {
      const std::string line = with_checksum(text) + "\n";
      const double start = board.now_ms();
      const std::string reply = board.command(with_checksum(text));
      times.push_back((board.now_ms() - start) * 1e3);
      bytes = line.size() + reply.size() + 1;
      board.run_ms(0.5);
    }
    std::sort(times.begin(), times.end());
    const double limit = double(bytes) * 10.0 / 115200.0 * 1e6;
    std::printf("| %s | %zu | %.0f | %.0f | %.2f |\n", text.c_str(), bytes, times[times.size() / 2], limit,
                times[times.size() / 2] / limit);
  }
  return 0;
}
