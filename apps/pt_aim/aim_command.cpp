// pt_aim: the pan and tilt pulses that put a world point on the optical axis (or any pixel)
// of a calibrated rig.
#include "pt_aim/aim_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/parse.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/calibration_file.hpp"

#include "pantilt/device/servo_link.hpp"

namespace pantilt::apps {
namespace {

/// Beyond this a target is more likely a length in millimetres than a point in metres: warned.
constexpr double kFarTarget_m = 100.0;

std::string json_number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

std::string json_string(const std::string& text) {
  std::string quoted = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    if (c == '\n') {
      quoted += "\\n";
      continue;
    }
    quoted += c;
  }
  return quoted + "\"";
}

/// The one JSON object a --json run prints: the aim's fields (the pulses and angles null
/// unless it succeeded; all null before an aim), its status, or "error" with the message when
/// the input or the device failed.
void print_json(const AimResult* r, AimSolver solver, std::ostream& out, const std::string& error = {}) {
  const bool aimed = r != nullptr && r->status == AimStatus::ok;
  const auto number = [&](double value, bool known) { return known ? json_number(value) : std::string("null"); };
  const std::string status = !error.empty() ? "error" : r != nullptr ? to_string(r->status) : "error";
  out << "{\"status\": " << json_string(status) << ", \"pan_rad\": " << number(aimed ? r->pan_rad : 0, aimed)
      << ", \"tilt_rad\": " << number(aimed ? r->tilt_rad : 0, aimed) << ", \"pan_us\": " << number(aimed ? r->pan_us : 0, aimed)
      << ", \"tilt_us\": " << number(aimed ? r->tilt_us : 0, aimed)
      << ", \"range_m\": " << number(r != nullptr ? r->range_m : 0, r != nullptr)
      << ", \"residual_m\": " << number(r != nullptr ? r->residual_m : 0, r != nullptr)
      << ", \"iterations\": " << (r != nullptr ? r->iterations : 0) << ", \"solver\": " << json_string(to_string(solver))
      << ", \"message\": " << json_string(!error.empty() ? error : r != nullptr ? r->message : "")
      << ", \"warning\": " << json_string(r != nullptr ? r->warning : "");
  const bool predicted = aimed && r->predicted_error.has_value();
  out << ", \"predicted_sigma_mm\": " << number(predicted ? r->predicted_error->sigma_mm : 0, predicted)
      << ", \"predicted_sigma_px\": " << number(predicted ? r->predicted_error->sigma_px : 0, predicted) << "}\n";
}

/// A failed aim prints its status and why, and no pulses (none would be right).
void print_text(const AimResult& r, AimSolver solver, std::ostream& out) {
  char line[160];
  std::snprintf(line, sizeof line, "status      %s\n", to_string(r.status));
  out << line;
  if (r.status != AimStatus::ok) {
    out << "message     " << r.message << "\n";
    return;
  }
  std::snprintf(line, sizeof line, "pan         %10.4f deg  %9.3f us  (firmware step: %.1f us)\n",
                rad_to_deg(r.pan_rad), r.pan_us, quantise_pulse_us(r.pan_us));
  out << line;
  std::snprintf(line, sizeof line, "tilt        %10.4f deg  %9.3f us  (firmware step: %.1f us)\n",
                rad_to_deg(r.tilt_rad), r.tilt_us, quantise_pulse_us(r.tilt_us));
  out << line;
  std::snprintf(line, sizeof line, "range       %.6f m\n", r.range_m);
  out << line;
  std::snprintf(line, sizeof line, "residual    %.3g m\n", r.residual_m);
  out << line;
  std::snprintf(line, sizeof line, "iterations  %d (%s)\n", r.iterations, to_string(solver));
  out << line;
  if (r.predicted_error) {
    std::snprintf(line, sizeof line, "predicted   %.2f mm, %.2f px  (1-sigma pointing error at the target)\n",
                  r.predicted_error->sigma_mm, r.predicted_error->sigma_px);
    out << line;
  }
}

/// The board, opened once for the run: its limits are read before anything is planned.
std::unique_ptr<device::ServoLink> open_device(const AimCommand& command) {
  device::SerialOptions options;
  options.banner_timeout_s = command.banner_timeout_s;
  return device::open_serial_link(*command.device, options);
}

/// Sends the pulses to the board and waits until its servos settled. With a model whose
/// servos have backlash, a move from above goes through a take-up pose first
/// (device::move_approaching), so that each servo arrives from below, as the aim's pulses
/// assume. What it did goes to `out`, both pulses of a take-up included.
void move_device(device::ServoLink& link, const AimCommand& command, double pan_us, double tilt_us,
                 const PanTiltModel* model, std::ostream& out, std::ostream& err) {
  const std::string& port = *command.device;
  const double timeout_s = command.settle_timeout_s;
  device::ServoStatus s;
  if (model != nullptr) {
    const device::ApproachedMove move = device::move_approaching(link, *model, pan_us, tilt_us, timeout_s);
    if (move.take_up) {
      out << "device      " << port << ": took up the backlash at pan " << move.take_up->pan_us << " us, tilt "
          << move.take_up->tilt_us << " us, then to pan " << move.approach.pan.pulse_us << " us, tilt "
          << move.approach.tilt.pulse_us << " us from below\n";
    }
    for (const std::string& warning : move.warnings()) err << "pt_aim: warning: " << warning << "\n";
    s = move.settled;
  } else {
    link.move(pan_us, tilt_us);
    s = link.wait_until_settled(timeout_s);
  }
  out << "device      " << port << " (" << link.firmware() << "): moved to pan " << s.pan_us << " us, tilt " << s.tilt_us
      << " us, settled\n";
}

/// The option checks that need no file: timeouts, and --pulses (raw pulses within the
/// firmware's bounds, with nothing that would aim). Throws InputError.
std::optional<std::pair<double, double>> checked_options(const AimCommand& command) {
  for (const auto& [value, name] : {std::pair{command.settle_timeout_s, "--settle-timeout"},
                                    std::pair{command.banner_timeout_s, "--banner-timeout"}}) {
    if (!(std::isfinite(value) && value > 0.0)) {
      std::ostringstream problem;
      problem << name << " " << value << ": must be a positive number of seconds";
      throw InputError(problem.str());
    }
  }
  if (!command.pulses) return std::nullopt;
  if (!command.target.empty() || command.pixel || command.from_us) {
    throw InputError("--pulses moves to raw pulses; it cannot be combined with --target, --pixel or --from");
  }
  if (!command.device) throw InputError("--pulses needs --device (it moves the board, nothing else)");
  const std::vector<double> pulses = parse_numbers(*command.pulses, 2, "--pulses");
  for (const auto& [pulse, joint] : {std::pair{pulses[0], "pan"}, std::pair{pulses[1], "tilt"}}) {
    if (pulse < kHobbyMin_us || pulse > kHobbyMax_us) {
      throw InputError("--pulses: " + std::string(joint) + " " + json_number(pulse) + " us is outside " +
                       json_number(kHobbyMin_us) + ".." + json_number(kHobbyMax_us) + " us, the firmware's bounds");
    }
  }
  return std::pair{pulses[0], pulses[1]};
}

}  // namespace

int run_aim(const AimCommand& command, std::ostream& out, std::ostream& err) {
  // With --json stdout holds exactly one JSON object, errors included; the rest goes to err.
  std::ostream& progress = command.json ? err : out;
  const auto failed = [&](int code, const std::string& message, const AimResult* result) {
    if (command.json) print_json(result, command.solver, out, message);
    err << "pt_aim: " << message << "\n";
    return code;
  };
  std::optional<std::pair<double, double>> pulses;
  try {
    pulses = checked_options(command);
  } catch (const Error& e) {
    return failed(kExitBadInput, e.what(), nullptr);
  }
  if (pulses) {
    try {
      move_device(*open_device(command), command, pulses->first, pulses->second, nullptr, progress, err);
    } catch (const Error& e) {
      return failed(kExitDevice, e.what(), nullptr);
    }
    if (command.json) {
      AimResult moved;
      moved.status = AimStatus::ok;
      moved.pan_us = pulses->first;
      moved.tilt_us = pulses->second;
      // No calibration: the angles and the range are unknown.
      moved.pan_rad = moved.tilt_rad = moved.range_m = moved.residual_m = std::numeric_limits<double>::quiet_NaN();
      print_json(&moved, command.solver, out);
    }
    return kExitOk;
  }
  AimResult result;
  std::optional<PanTiltModel> calibrated;
  std::unique_ptr<device::ServoLink> link;
  try {
    if (command.calibration_path.empty() || command.target.empty()) {
      throw InputError("--calib and --target are needed to aim (or --device with --pulses to move)");
    }
    const io::Calibration calibration = io::read_calibration(command.calibration_path);
    calibrated = calibration.model;
    if (command.device) {
      // The board's limits first: the aim is planned inside them.
      try {
        link = open_device(command);
        calibrated = device::within_board_limits(*calibrated, link->limits());
      } catch (const Error& e) {
        return failed(kExitDevice, e.what(), nullptr);
      }
    }
    const PanTiltModel& model = *calibrated;
    if (command.target.rfind("--", 0) == 0) {
      throw InputError("--target needs X,Y,Z in metres, not the option " + command.target + " (write --target=X,Y,Z)");
    }
    const std::vector<double> target = parse_numbers(command.target, 3, "--target");
    AimOptions options;
    options.solver = command.solver;
    options.uncertainty = io::model_uncertainty(calibration);
    if (command.pixel) {
      const std::vector<double> pixel = parse_numbers(*command.pixel, 2, "--pixel");
      options.pixel = Eigen::Vector2d(pixel[0], pixel[1]);
    }
    if (command.from_us) {
      const std::vector<double> from = parse_numbers(*command.from_us, 2, "--from");
      const auto check = [&](const ServoMap& servo, double pulse_us, const char* joint) {
        if (!servo.pulse_within_limits(pulse_us)) {
          throw InputError("--from: " + std::string(joint) + " " + std::to_string(pulse_us) +
                           " us is outside the calibrated limits [" + std::to_string(servo.min_us()) + ", " +
                           std::to_string(servo.max_us()) + "] us");
        }
      };
      check(model.pan_servo, from[0], "pan");
      check(model.tilt_servo, from[1], "tilt");
      options.from = model.angles_from_pulses(from[0], from[1]);
    }
    result = aim(model, Eigen::Vector3d(target[0], target[1], target[2]), options);
  } catch (const Error& e) {
    return failed(kExitBadInput, e.what(), nullptr);
  }
  if (result.status == AimStatus::out_of_limits && link) {
    char limits[200];
    std::snprintf(limits, sizeof limits, " (within the board's limits: pan %.1f..%.1f us, tilt %.1f..%.1f us)",
                  calibrated->pan_servo.min_us(), calibrated->pan_servo.max_us(), calibrated->tilt_servo.min_us(),
                  calibrated->tilt_servo.max_us());
    result.message += limits;
  }
  if (result.status != AimStatus::ok) {
    if (command.json) print_json(&result, command.solver, out);
    if (!command.json) print_text(result, command.solver, out);
    err << "pt_aim: cannot aim at the target (" << to_string(result.status) << "): " << result.message << "\n";
    return kExitUnreachable;
  }
  if (!command.json) print_text(result, command.solver, out);
  if (!result.warning.empty()) err << "pt_aim: warning: " << result.warning << "\n";
  // Metres, as everywhere in pantilt: a target given in millimetres lands a thousand times too far.
  if (const double range_m = result.range_m; range_m > kFarTarget_m) {
    err << "pt_aim: warning: the target is " << std::lround(range_m) << " m away; --target is in metres (were these "
        << "millimetres? then " << std::lround(range_m) << " mm is " << range_m / 1e3 << " m)\n";
  }
  if (link) {
    try {
      move_device(*link, command, result.pan_us, result.tilt_us, &*calibrated, progress, err);
    } catch (const Error& e) {
      return failed(kExitDevice, e.what(), &result);
    }
  }
  if (command.json) print_json(&result, command.solver, out);
  return kExitOk;
}

}  // namespace pantilt::apps
