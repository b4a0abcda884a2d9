// The options' names in each interface, and the remedies of calib's findings (diagnostics.hpp).
#include "pantilt/pipeline/diagnostics.hpp"

namespace pantilt::pipeline {
namespace {

struct Names {
  const char* command_line;
  const char* python;
  bool is_flag = false;
  bool is_number = false;
};

Names names_of(Option option) {
  switch (option) {
    case Option::method: return {"--method", "method"};
    case Option::intrinsics: return {"--intrinsics", "intrinsics"};
    case Option::servo_maps: return {"--servo-maps", "servo_maps"};
    case Option::noise: return {"--noise", "noise"};
    case Option::pixel_sigma: return {"--pixel-sigma", "pixel_sigma_px", false, true};
    case Option::sigma_mm: return {"--sigma-mm", "sigma_mm", false, true};
    case Option::mode: return {"--mode", "mode"};
    case Option::corners_only: return {"--corners-only", "corners_only", true};
    case Option::camera_file: return {"--camera-file", "camera_file"};
    case Option::threads: return {"--threads", "threads", false, true};
    case Option::strict: return {"--strict", "strict", true};
  }
  return {"?", "?"};
}

}  // namespace

std::string option_name(Option option, Interface interface) {
  const Names names = names_of(option);
  return interface == Interface::command_line ? names.command_line : names.python;
}

std::string option_set(Option option, const std::string& value, Interface interface) {
  const Names names = names_of(option);
  if (interface == Interface::command_line) return names.is_flag ? names.command_line : std::string(names.command_line) + " " + value;
  if (names.is_flag) return std::string(names.python) + "=True";
  return std::string(names.python) + "=" + (names.is_number ? value : "'" + value + "'");
}

std::string phrase(const calib::Diagnostic& d, Interface interface) {
  const auto set = [interface](Option option, const std::string& value) { return option_set(option, value, interface); };
  const auto name = [interface](Option option) { return option_name(option, interface); };
  const std::string finding = calib::describe(d);
  switch (d.code) {
    case calib::Diagnostic::Code::misfit:
    case calib::Diagnostic::Code::misfit_frames:
      if (d.measured == calib::Measured::corners_3d) {
        return finding + ": the camera's intrinsics (rig.yaml, " + name(Option::camera_file) +
               "), the board's size or the noise model (" + name(Option::noise) + ", " + name(Option::pixel_sigma) +
               ") may be wrong; with images, " + set(Option::method, "bundle") +
               (interface == Interface::command_line ? " " : ", ") + set(Option::intrinsics, "refine") +
               " fits the camera too";
      }
      if (d.camera_held) return finding + ": the camera's intrinsics may not fit these images: try " + set(Option::intrinsics, "refine");
      return finding + ": the board's size, the detection or the noise model (" + name(Option::pixel_sigma) + ") may be wrong";
    case calib::Diagnostic::Code::held_camera_did_not_converge:
      return finding + ": try " + set(Option::intrinsics, "refine") + " (or check rig.yaml's or " +
             name(Option::camera_file) + "'s intrinsics)";
    case calib::Diagnostic::Code::noise_beyond_images:
      return finding + " (the camera's intrinsics, the lens' distortion, the board's squares, or the detection)";
    case calib::Diagnostic::Code::held_quantity_off:
      if (d.quantity == calib::HeldQuantity::square_size) {
        return finding + ": measure the printed squares (a ruler across ten of them) and set board.square_m in rig.yaml";
      }
      if (d.quantity == calib::HeldQuantity::k3) return finding + ": the calibration holds k3 at the camera's value";
      if (d.quantity == calib::HeldQuantity::rest_pulse) {
        return finding + ": the rest frame (the world) must be taken with the servo settled at its rest pulse; check "
                         "frames.csv's rest frame and rig.yaml's pan_rest_us and tilt_rest_us, or take the sweep again letting the servo settle";
      }
      return finding + ": check the camera's intrinsics (rig.yaml, " + name(Option::camera_file) + "), or try " +
             set(Option::intrinsics, "refine") + " to fit them with the rig";
    case calib::Diagnostic::Code::axes_crossed:
      return finding + ": if the channels are swapped, swap the servos' wiring (or the firmware's channels) and sweep again";
    case calib::Diagnostic::Code::move_off_map:
    case calib::Diagnostic::Code::map_still_off:
      break;
  }
  return finding;
}

std::vector<std::string> warnings(const calib::Result& result, Interface interface) {
  std::vector<std::string> phrased;
  for (const calib::Diagnostic& d : result.diagnostics) phrased.push_back(phrase(d, interface));
  return phrased;
}

}  // namespace pantilt::pipeline
