/// @file servo_link.hpp
/// The host's side of the serial link to the pantilt firmware (docs/protocol.md): a
/// ServoLink interface and its serial implementation (libserial). Opens the port, waits for
/// the board's banner (opening resets an Uno through DTR), checks that it is this firmware,
/// sends every command with its checksum, checks every reply's, resends a command (they are
/// all absolute, so a resend is safe) on a timeout or a corrupted line, and polls until a
/// move has settled. Pulses go out on the firmware's 0.5 us step (pulse_text, with core's
/// quantise_pulse_us, which the callers that plan pulses use too).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/core/error.hpp"
#include "pantilt/core/pan_tilt_model.hpp"

namespace pantilt::device {

/// The board could not be reached or did not do what was asked; the message says which and
/// what to do.
class DeviceError : public Error {
 public:
  using Error::Error;
};

struct ServoStatus {
  double pan_us = 0.0;
  double tilt_us = 0.0;
  double target_pan_us = 0.0;
  double target_tilt_us = 0.0;
  bool settled = false;
  bool attached = false;
};

/// The pulse limits the firmware enforces (EEPROM), us.
struct ServoLimits {
  double pan_min_us = 0.0;
  double pan_max_us = 0.0;
  double tilt_min_us = 0.0;
  double tilt_max_us = 0.0;
};

class ServoLink {
 public:
  virtual ~ServoLink() = default;
  /// Commands both servos (rounded to 0.5 us); throws DeviceError when the firmware refuses
  /// (outside its limits: the reply's message) or does not answer.
  virtual void move(double pan_us, double tilt_us) = 0;
  virtual ServoStatus status() = 0;
  virtual ServoLimits limits() = 0;
  /// Polls the status until both servos reached their targets; throws DeviceError after
  /// `timeout_s`.
  virtual ServoStatus wait_until_settled(double timeout_s) = 0;
  /// "pantilt-fw 1.0.0"
  virtual std::string firmware() const = 0;
  /// The board's clock, s: what the loops that drive it (a session's settle time) wait on. The
  /// serial link's is the host's steady clock; a simulated board's is its own, so that tests
  /// run those loops faster than real time.
  virtual double now_s() = 0;
  /// Waits `seconds` on the board's clock (the serial link sleeps; a simulated board advances
  /// its time). Loops that drive hardware wait through this, never on a wall-clock sleep.
  virtual void wait_s(double seconds) = 0;
};

struct SerialOptions {
  double banner_timeout_s = 3.0;  ///< an Uno's bootloader takes about 1.5 s after the reset
  double reply_timeout_s = 0.5;
  int attempts = 4;               ///< sends of one command before giving up
};

/// Opens `port` at 115200 baud. Throws DeviceError: no such port; permission denied (with
/// the group to join); not this firmware; no reply.
std::unique_ptr<ServoLink> open_serial_link(const std::string& port, const SerialOptions& options = {});

/// The model with each servo's limits narrowed to the board's (the firmware refuses pulses
/// beyond them), so that an aim is planned, and its backlash taken up, inside what the board
/// takes. Throws DeviceError when they leave no range holding a rest pulse (another board?).
PanTiltModel within_board_limits(PanTiltModel model, const ServoLimits& board);

/// A move made as the aim's pulses assume (ApproachedMove): where the take-up pose settled
/// when one was needed, and where the final pose settled.
struct ApproachedMove {
  PoseApproach approach;
  std::optional<ServoStatus> take_up;
  ServoStatus settled;
  /// One sentence per servo whose take-up was cut short by its lower limit (servo_approach's
  /// short_us): it may stay that far above the aimed angle.
  std::vector<std::string> warnings() const;
};

/// Moves to (pan_us, tilt_us) arriving from below, as aim()'s pulses assume: with a model
/// whose servos have backlash, a move from above goes through a take-up pose first
/// (pose_approach, from the board's last targets, inside the model's limits: within_board_limits
/// narrows them to the board's), each pose waited
/// for until settled (DeviceError after `settle_timeout_s`). pt_aim --device and the Python
/// ServoLink.move_to move this way.
ApproachedMove move_approaching(ServoLink& link, const PanTiltModel& model, double pan_us, double tilt_us,
                                double settle_timeout_s);

/// The moves of an approach planned already (a servo held where it is: its final pulse the
/// one it has, no take-up): the take-up pose when one is needed, then the final one, each
/// waited for until settled.
ApproachedMove move_through(ServoLink& link, const PoseApproach& approach, double settle_timeout_s);

/// The line the host sends for a command: text, '*', the CRC-8 of the text in two hex digits.
std::string with_checksum(const std::string& text);

/// Whether a received line's checksum holds; when it does, its text (without `*HH`) in `text`.
bool verify_checksum(const std::string& line, std::string& text);

/// The firmware's step: a pulse rounded to 0.5 us, as text ("1512.5", "1500").
std::string pulse_text(double pulse_us);

}  // namespace pantilt::device
