/// @file sim_board.hpp
/// The real firmware ELF on a simulated ATmega328P at 16 MHz (libsimavr): bytes into its UART,
/// its bytes and reply lines out, and the widths of the pulses on PB1 (D9, pan) and PB2 (D10,
/// tilt) timed in CPU cycles. Used by pt_fwsim, the firmware tests and bench_firmware.
//
// simavr 1.6 workaround: in Timer1 mode 14 a write to OCR1A/OCR1B does not take effect until
// the timer is reconfigured (simavr issue 579); on real hardware OCR1x are double buffered
// and the new width starts with the next frame. The board hooks the writes to OCR1AL/OCR1BL
// and, at the next rising edge of PB1 (the frame's BOTTOM), one cycle later reconfigures
// the timer through AVR_IOCTL_TIMER_SET_VIRTCLK('1') with 0 (the internal clock), which
// keeps its phase. So the widths measured are the hardware's: the new one from the next
// frame, (OCR1x + 1) ticks of 0.5 us.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

struct avr_t;
struct avr_irq_t;

namespace pantilt::fwsim {

class SimBoard {
 public:
  explicit SimBoard(const std::string& elf_path);
  ~SimBoard();
  SimBoard(const SimBoard&) = delete;
  SimBoard& operator=(const SimBoard&) = delete;

  /// Runs the simulation for this much simulated time.
  void run_ms(double ms);
  /// Queues bytes for the UART (fed as fast as its receiver takes them).
  void send(const std::string& bytes);
  /// The next complete line from the UART (without its LF), running up to `timeout_ms` of
  /// simulated time; empty when none came.
  std::string read_line(double timeout_ms = 100.0);
  /// Sends `line` + LF and returns the reply line.
  std::string command(const std::string& line, double timeout_ms = 100.0);
  /// Everything the UART sent since the last call (or read_line), and forgets it.
  std::string take_output();
  /// The widths (us) of the complete high pulses on PB1 (joint 0) or PB2 (joint 1) seen so
  /// far, oldest first, and forgets them.
  std::vector<double> take_widths(int joint);
  /// The level of PB1 / PB2 now.
  bool level(int joint) const { return level_[joint]; }
  /// A reset like the reset pin's (EEPROM kept).
  void reset();
  double now_ms() const;

 private:
  static void on_uart(avr_irq_t* irq, uint32_t value, void* board);
  static void on_xon(avr_irq_t* irq, uint32_t value, void* board);
  static void on_xoff(avr_irq_t* irq, uint32_t value, void* board);
  static void on_pb1(avr_irq_t* irq, uint32_t value, void* board);
  static void on_pb2(avr_irq_t* irq, uint32_t value, void* board);
  static void on_ocr_write(avr_t* avr, uint16_t address, uint8_t value, void* board);
  void on_pin(int joint, bool high);
  void step();

  avr_t* avr_ = nullptr;
  std::string received_;
  std::deque<uint8_t> to_send_;
  bool can_send_ = false;
  bool ocr_written_ = false;
  bool level_[2] = {false, false};
  std::uint64_t rise_cycle_[2] = {0, 0};
  std::vector<double> widths_[2];
};

}  // namespace pantilt::fwsim
