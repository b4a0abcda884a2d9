// The serial ServoLink (servo_link.hpp) on libserial 1.0. Its SerialPort's destructor aborts
// the process when Close() throws (the other end has vanished), so the port is owned by a
// wrapper that closes it itself and, if that throws, lets the object go rather than
// destroying it (the file descriptor is lost with it; the process survives).
#include "pantilt/device/servo_link.hpp"

#include <libserial/SerialPort.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>
#include <vector>

#include "pantilt/core/servo_map.hpp"
#include <sys/file.h>

#include <cerrno>

#include "protocol.h"

namespace pantilt::device {

namespace {

/// The firmware's reply to a line that arrived corrupted ("error:4 ...").
const std::string kChecksumError = "error:" + std::to_string(int(pantilt_fw::kBadChecksum)) + " ";

class OwnedPort {
 public:
  explicit OwnedPort(const std::string& name) : port_(new LibSerial::SerialPort) {
    port_->Open(name);
    // One host at a time: two would interleave their lines and read each other's replies
    // (an exclusive advisory lock, as pyserial's exclusive=True takes).
    if (::flock(port_->GetFileDescriptor(), LOCK_EX | LOCK_NB) != 0 && errno == EWOULDBLOCK) {
      port_->Close();
      delete port_;
      throw DeviceError("in use by another program (another pt_aim or pt_calibrate on this board?): one at a time");
    }
    port_->SetBaudRate(LibSerial::BaudRate::BAUD_115200);
    port_->SetCharacterSize(LibSerial::CharacterSize::CHAR_SIZE_8);
    port_->SetParity(LibSerial::Parity::PARITY_NONE);
    port_->SetStopBits(LibSerial::StopBits::STOP_BITS_1);
    port_->SetFlowControl(LibSerial::FlowControl::FLOW_CONTROL_NONE);
  }
  ~OwnedPort() {
    try {
      port_->Close();
      delete port_;
    } catch (...) {
      // Close() threw: the port vanished. Deleting would abort; the object is let go.
    }
  }
  OwnedPort(const OwnedPort&) = delete;
  OwnedPort& operator=(const OwnedPort&) = delete;
  LibSerial::SerialPort& operator*() { return *port_; }

 private:
  LibSerial::SerialPort* port_;
};

class SerialLink : public ServoLink {
 public:
  SerialLink(const std::string& name, const SerialOptions& options) : name_(name), options_(options) {
    if (::access(name.c_str(), F_OK) != 0) {
      throw DeviceError(name + ": no such port (is the board plugged in? ls /dev/ttyACM* /dev/ttyUSB*)");
    }
    if (::access(name.c_str(), R_OK | W_OK) != 0) {
      throw DeviceError(name + ": permission denied; join the group that owns it (usually dialout: sudo usermod -aG "
                               "dialout $USER, then log in again)");
    }
    try {
      port_ = std::make_unique<OwnedPort>(name);
    } catch (const std::exception& e) {
      throw DeviceError(name + ": cannot open the port: " + e.what());
    }
    // The banner after the reset that opening the port causes; a board that did not reset
    // (no DTR) says nothing, and is asked for its version instead.
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(options.banner_timeout_s);
    while (std::chrono::steady_clock::now() < deadline) {
      if (!read_line(line, 100)) continue;
      std::string text;
      if (verify_checksum(line, text) && text.rfind("pantilt-fw ", 0) == 0) {
        firmware_ = text.substr(0, text.rfind(" ready"));
        break;
      }
    }
    // A line end first: whatever partial line the board holds (a previous host's, noise) ends
    // there and is answered or skipped, instead of spoiling the first command.
    try {
      (**port_).Write("\n");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    } catch (const std::exception& e) {
      throw DeviceError(name + ": cannot write to the port: " + e.what());
    }
    const std::string version = command("V");
    if (version.rfind("ok V pantilt-fw ", 0) != 0) {
      throw DeviceError(name + ": not the pantilt firmware (it answered '" + version + "' to V)");
    }
    firmware_ = version.substr(5);
  }

  void move(double pan_us, double tilt_us) override {
    const std::string pan = pulse_text(pan_us);
    const std::string tilt = pulse_text(tilt_us);
    const std::string reply = command("M " + pan + " " + tilt);
    if (reply.rfind("ok M ", 0) != 0) throw DeviceError(name_ + ": the board refused the move: " + reply);
    // The board echoes what it will do: anything but the pulses sent is a board gone wrong.
    const std::vector<std::string> fields = reply_fields(reply, "M", 2, "move");
    if (fields[0] != pan || fields[1] != tilt) {
      throw DeviceError(name_ + ": the board acknowledged other pulses than were sent (sent M " + pan + " " + tilt +
                        ", it answered '" + reply + "')");
    }
  }

  ServoStatus status() override {
    const std::string reply = command("S");
    const std::vector<std::string> fields = reply_fields(reply, "S", 6, "status");
    ServoStatus s;
    s.pan_us = reply_pulse(fields[0], reply, "status");
    s.tilt_us = reply_pulse(fields[1], reply, "status");
    s.target_pan_us = reply_pulse(fields[2], reply, "status");
    s.target_tilt_us = reply_pulse(fields[3], reply, "status");
    if ((fields[4] != "settled" && fields[4] != "moving") || (fields[5] != "attached" && fields[5] != "detached")) {
      throw DeviceError(name_ + ": a status reply that does not parse: '" + reply + "'");
    }
    s.settled = fields[4] == "settled";
    s.attached = fields[5] == "attached";
    if (s.settled && (s.pan_us != s.target_pan_us || s.tilt_us != s.target_tilt_us)) {
      throw DeviceError(name_ + ": a status reply that says settled away from its targets: '" + reply + "'");
    }
    return s;
  }

  ServoLimits limits() override {
    const std::string reply = command("L");
    const std::vector<std::string> fields = reply_fields(reply, "L", 4, "limits");
    const ServoLimits limits{reply_pulse(fields[0], reply, "limits"), reply_pulse(fields[1], reply, "limits"),
                             reply_pulse(fields[2], reply, "limits"), reply_pulse(fields[3], reply, "limits")};
    if (!(limits.pan_min_us < limits.pan_max_us) || !(limits.tilt_min_us < limits.tilt_max_us)) {
      throw DeviceError(name_ + ": a limits reply with a minimum not below its maximum: '" + reply + "'");
    }
    return limits;
  }

  ServoStatus wait_until_settled(double timeout_s) override {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (;;) {
      const ServoStatus s = status();
      if (s.settled) return s;
      if (std::chrono::steady_clock::now() > deadline) {
        throw DeviceError(name_ + ": the servos did not settle within " + std::to_string(timeout_s) + " s");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

  std::string firmware() const override { return firmware_; }

  double now_s() override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
  void wait_s(double seconds) override {
    if (seconds > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  }

 private:
  bool read_line(std::string& line, int timeout_ms) {
    try {
      (**port_).ReadLine(line, '\n', std::size_t(timeout_ms));
    } catch (const LibSerial::ReadTimeout&) {
      return false;
    } catch (const std::exception& e) {
      throw DeviceError(name_ + ": the port failed: " + e.what());
    }
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    return true;
  }

  /// The fields after "ok <command>" of a reply; DeviceError unless there are `count`.
  std::vector<std::string> reply_fields(const std::string& reply, const char* command_name, std::size_t count,
                                        const char* what) const {
    std::istringstream words(reply);
    std::string ok;
    std::string name;
    std::vector<std::string> fields;
    words >> ok >> name;
    for (std::string field; words >> field;) fields.push_back(field);
    if (ok != "ok" || name != command_name || fields.size() != count) {
      throw DeviceError(name_ + ": a " + what + " reply that does not parse: '" + reply + "'");
    }
    return fields;
  }

  /// A pulse as the firmware writes one: digits, then ".5" or nothing, within the firmware's
  /// hard range 500..2500 us. Anything else (nan, inf, 1e3, a sign, a pulse no servo takes)
  /// is a board gone wrong, not a number to use.
  double reply_pulse(const std::string& field, const std::string& reply, const char* what) const {
    const std::size_t end = field.find_first_not_of("0123456789");
    const std::size_t whole = end == std::string::npos ? field.size() : end;
    const bool form = whole >= 1 && whole <= 4 && (end == std::string::npos || field.substr(end) == ".5");
    const double value = form ? std::strtod(field.c_str(), nullptr) : std::nan("");
    if (!(value >= pantilt_fw::kHardMinHalfUs / 2.0 && value <= pantilt_fw::kHardMaxHalfUs / 2.0)) {
      throw DeviceError(name_ + ": a " + what + " reply that does not parse: '" + reply + "' ('" + field +
                        "' is not a pulse of 500..2500 us)");
    }
    return value;
  }

  /// Sends `text` with its checksum and returns the reply's text; resends on a timeout, a
  /// corrupted reply or the firmware's kBadChecksum error (the command was corrupted on the
  /// way).
  std::string command(const std::string& text) {
    const std::string line = with_checksum(text) + "\n";
    for (int attempt = 0; attempt < options_.attempts; ++attempt) {
      try {
        (**port_).FlushInputBuffer();
        (**port_).Write(line);
        (**port_).DrainWriteBuffer();
      } catch (const std::exception& e) {
        throw DeviceError(name_ + ": cannot write to the port: " + e.what());
      }
      std::string reply;
      std::string reply_text;
      if (!read_line(reply, int(options_.reply_timeout_s * 1e3))) continue;
      if (!verify_checksum(reply, reply_text)) continue;
      if (reply_text.rfind(kChecksumError, 0) == 0) continue;
      return reply_text;
    }
    throw DeviceError(name_ + ": no valid reply to '" + text + "' after " + std::to_string(options_.attempts) +
                      " attempts (is it the pantilt firmware, at 115200 baud?)");
  }

  std::string name_;
  SerialOptions options_;
  std::unique_ptr<OwnedPort> port_;
  std::string firmware_;
};

}  // namespace

std::string with_checksum(const std::string& text) {
  char suffix[4];
  std::snprintf(suffix, sizeof suffix, "*%02X",
                pantilt_fw::crc8(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
  return text + suffix;
}

bool verify_checksum(const std::string& line, std::string& text) {
  const std::size_t star = line.rfind('*');
  if (star == std::string::npos || star + 3 != line.size()) return false;
  text = line.substr(0, star);
  return with_checksum(text) == line;
}

std::string pulse_text(double pulse_us) {
  const double q = quantise_pulse_us(pulse_us);
  char text[32];
  std::snprintf(text, sizeof text, q == std::floor(q) ? "%.0f" : "%.1f", q);
  return text;
}

std::unique_ptr<ServoLink> open_serial_link(const std::string& port, const SerialOptions& options) {
  return std::make_unique<SerialLink>(port, options);
}

}  // namespace pantilt::device
