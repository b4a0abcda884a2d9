// SimBoard (sim_board.hpp) on libsimavr 1.6.
#include "pantilt/fwsim/sim_board.hpp"

#include <simavr/avr_ioport.h>
#include <simavr/avr_timer.h>
#include <simavr/avr_uart.h>
#include <simavr/sim_avr.h>
#include <simavr/sim_elf.h>
#include <simavr/sim_io.h>

#include <cerrno>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace pantilt::fwsim {

namespace {

constexpr double kHz = 16e6;
constexpr uint16_t kOcr1al = 0x88;  // data addresses of OCR1AL and OCR1BL on the ATmega328P
constexpr uint16_t kOcr1bl = 0x8A;

void no_sleep(avr_t*, avr_cycle_count_t) {}  // run as fast as the host can, not in real time

/// simavr's chatter ("Loaded 5748 .text", timer set-ups) to stdout would mix with a tool's
/// output: only its errors, to stderr.
void errors_only(avr_t*, const int level, const char* format, va_list arguments) {
  if (level <= LOG_ERROR) std::vfprintf(stderr, format, arguments);
}

avr_cycle_count_t reconfigure_timer1(avr_t* avr, avr_cycle_count_t, void*) {
  uint8_t internal_clock = 0;
  avr_ioctl(avr, AVR_IOCTL_TIMER_SET_VIRTCLK('1'), &internal_clock);
  return 0;
}

/// Refuses a file that is not a whole AVR executable before simavr reads it (it trusts every
/// offset in the file: a host program or a truncated ELF crashes it): a 32-bit little-endian
/// ELF for machine 83 (EM_AVR) whose program and section headers, and every section's bytes,
/// lie within the file, with a non-empty .text.
void check_avr_elf(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) throw std::runtime_error(path + ": cannot open the firmware ELF: " + std::strerror(errno));
  std::string bytes;
  char chunk[65536];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, file)) > 0 && bytes.size() < (std::size_t(1) << 24);) {
    bytes.append(chunk, n);
  }
  std::fclose(file);
  const auto fail = [&](const std::string& what) { throw std::runtime_error(path + ": " + what + " (the firmware is pantilt.elf, built for the ATmega328P)"); };
  // Whether [offset, offset + size) lies within the file (no overflow), else refused.
  const auto within = [&](std::uint64_t offset, std::uint64_t size) {
    if (offset > bytes.size() || size > bytes.size() - offset) fail("truncated: the ELF's headers point past its end");
  };
  // A little-endian field of `size` bytes (at most 4) at `offset`.
  const auto read = [&](std::uint64_t offset, std::size_t size) -> std::uint64_t {
    within(offset, size);
    std::uint64_t value = 0;
    for (std::size_t i = 0; i < size; ++i) value |= std::uint64_t(std::uint8_t(bytes[offset + i])) << (8 * i);
    return value;
  };
  if (bytes.size() < 52 || bytes.compare(0, 4, "\x7f" "ELF") != 0) fail("not an ELF file (the .hex is not what simavr runs)");
  if (bytes[4] != 1 || bytes[5] != 1) fail("a 64-bit or big-endian ELF, a program for another machine");
  const std::uint64_t machine = read(18, 2);
  if (machine != 83) fail("an ELF for machine " + std::to_string(machine) + ", not an AVR microcontroller (83)");
  const std::size_t phoff = read(28, 4), shoff = read(32, 4), phentsize = read(42, 2), phnum = read(44, 2),
                    shentsize = read(46, 2), shnum = read(48, 2), shstrndx = read(50, 2);
  if (phnum == 0 || phentsize < 32 || shnum == 0 || shentsize < 40 || shstrndx >= shnum) fail("an ELF without its headers");
  within(phoff, phentsize * phnum);
  within(shoff, shentsize * shnum);
  for (std::size_t i = 0; i < phnum; ++i) within(read(phoff + i * phentsize + 4, 4), read(phoff + i * phentsize + 16, 4));
  const std::size_t names = read(shoff + shstrndx * shentsize + 16, 4);
  bool text = false;
  for (std::size_t i = 0; i < shnum; ++i) {
    const std::size_t header = shoff + i * shentsize;
    const std::size_t type = read(header + 4, 4), offset = read(header + 16, 4), size = read(header + 20, 4);
    if (type != 8) within(offset, size);  // SHT_NOBITS (.bss) has no bytes in the file
    const std::size_t name = names + read(header, 4);
    if (name + 6 <= bytes.size() && bytes.compare(name, 6, std::string(".text\0", 6)) == 0 && size > 0) text = true;
  }
  if (!text) fail("an ELF without program code (.text)");
}

}  // namespace

SimBoard::SimBoard(const std::string& elf_path) {
  check_avr_elf(elf_path);
  avr_global_logger_set(errors_only);
  elf_firmware_t firmware;
  std::memset(&firmware, 0, sizeof firmware);
  if (elf_read_firmware(elf_path.c_str(), &firmware) != 0) throw std::runtime_error(elf_path + ": cannot read the ELF");
  // Arduino ELFs carry no .mmcu section: the part and clock are set here.
  std::strcpy(firmware.mmcu, "atmega328p");
  firmware.frequency = std::uint32_t(kHz);
  avr_ = avr_make_mcu_by_name(firmware.mmcu);
  if (avr_ == nullptr) throw std::runtime_error("simavr has no atmega328p");
  avr_init(avr_);
  avr_load_firmware(avr_, &firmware);
  // The board holds its own copy now; the ELF reader's buffers are ours to free.
  std::free(firmware.flash);
  std::free(firmware.eeprom);
  std::free(firmware.fuse);
  std::free(firmware.lockbits);
#if ELF_SYMBOLS
  for (std::uint32_t i = 0; i < firmware.symbolcount; ++i) std::free(firmware.symbol[i]);
  std::free(firmware.symbol);
#endif
  avr_->sleep = no_sleep;
  // The UART's defaults sleep while polled and echo lines to stdout: off.
  std::uint32_t flags = 0;
  avr_ioctl(avr_, AVR_IOCTL_UART_GET_FLAGS('0'), &flags);
  flags &= ~std::uint32_t(AVR_UART_FLAG_STDIO | AVR_UART_FLAG_POLL_SLEEP);
  avr_ioctl(avr_, AVR_IOCTL_UART_SET_FLAGS('0'), &flags);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUTPUT), on_uart, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XON), on_xon, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_OUT_XOFF), on_xoff, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('B'), 1), on_pb1, this);
  avr_irq_register_notify(avr_io_getirq(avr_, AVR_IOCTL_IOPORT_GETIRQ('B'), 2), on_pb2, this);
  avr_register_io_write(avr_, kOcr1al, on_ocr_write, this);
  avr_register_io_write(avr_, kOcr1bl, on_ocr_write, this);
}

SimBoard::~SimBoard() {
  if (avr_ != nullptr) avr_terminate(avr_);
}

void SimBoard::on_uart(avr_irq_t*, uint32_t value, void* board) {
  static_cast<SimBoard*>(board)->received_ += char(value);
}
void SimBoard::on_xon(avr_irq_t*, uint32_t, void* board) { static_cast<SimBoard*>(board)->can_send_ = true; }
void SimBoard::on_xoff(avr_irq_t*, uint32_t, void* board) { static_cast<SimBoard*>(board)->can_send_ = false; }
void SimBoard::on_pb1(avr_irq_t*, uint32_t value, void* board) { static_cast<SimBoard*>(board)->on_pin(0, value != 0); }
void SimBoard::on_pb2(avr_irq_t*, uint32_t value, void* board) { static_cast<SimBoard*>(board)->on_pin(1, value != 0); }

void SimBoard::on_ocr_write(avr_t*, uint16_t, uint8_t, void* board) { static_cast<SimBoard*>(board)->ocr_written_ = true; }

void SimBoard::on_pin(int joint, bool high) {
  if (high == level_[joint]) return;
  level_[joint] = high;
  if (high) {
    rise_cycle_[joint] = avr_->cycle;
    if (joint == 0 && ocr_written_) {
      // The frame's BOTTOM: the widths written during the last frame start now.
      ocr_written_ = false;
      avr_cycle_timer_register(avr_, 1, reconfigure_timer1, nullptr);
    }
  } else if (rise_cycle_[joint] != 0) {
    widths_[joint].push_back(double(avr_->cycle - rise_cycle_[joint]) / (kHz / 1e6));
  }
}

void SimBoard::step() {
  if (can_send_ && !to_send_.empty()) {
    avr_raise_irq(avr_io_getirq(avr_, AVR_IOCTL_UART_GETIRQ('0'), UART_IRQ_INPUT), to_send_.front());
    to_send_.pop_front();
  }
  const int state = avr_run(avr_);
  if (state == cpu_Done || state == cpu_Crashed) throw std::runtime_error("the simulated board stopped");
}

void SimBoard::run_ms(double ms) {
  const avr_cycle_count_t end = avr_->cycle + avr_cycle_count_t(ms * kHz / 1e3);
  while (avr_->cycle < end) step();
}

void SimBoard::send(const std::string& bytes) { to_send_.insert(to_send_.end(), bytes.begin(), bytes.end()); }

std::string SimBoard::read_line(double timeout_ms) {
  const avr_cycle_count_t end = avr_->cycle + avr_cycle_count_t(timeout_ms * kHz / 1e3);
  while (received_.find('\n') == std::string::npos && avr_->cycle < end) step();
  const std::size_t newline = received_.find('\n');
  if (newline == std::string::npos) return "";
  const std::string line = received_.substr(0, newline);
  received_.erase(0, newline + 1);
  return line;
}

std::string SimBoard::command(const std::string& line, double timeout_ms) {
  send(line + "\n");
  return read_line(timeout_ms);
}

std::string SimBoard::take_output() {
  std::string out;
  out.swap(received_);
  return out;
}

std::vector<double> SimBoard::take_widths(int joint) {
  std::vector<double> widths;
  widths.swap(widths_[joint]);
  return widths;
}

void SimBoard::reset() {
  avr_reset(avr_);
  to_send_.clear();
  received_.clear();
  can_send_ = false;
}

double SimBoard::now_ms() const { return double(avr_->cycle) / (kHz / 1e3); }

}  // namespace pantilt::fwsim
