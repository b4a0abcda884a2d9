// describe() (diagnostics.hpp): each finding in words, without what to do about it in any one
// interface's terms (pipeline/diagnostics.cpp adds that).
#include "pantilt/calib/diagnostics.hpp"

#include <cmath>
#include <cstdio>

#include "internal.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib {

const char* to_string(Servo servo) { return servo == Servo::pan ? "pan" : "tilt"; }

namespace {

/// What the residuals were of, and what the noise model they were whitened by is called.
const char* measured_name(Measured measured) {
  switch (measured) {
    case Measured::corners_3d: return "3D corners";
    case Measured::pixels: return "corners' pixels";
    case Measured::pixels_and_depths: return "corners' pixels and depths";
  }
  return "?";
}

const char* noise_model_name(Measured measured) {
  return measured == Measured::corners_3d ? "their noise model" : "the detector's noise";
}

}  // namespace

std::string describe(const Diagnostic& d) {
  char text[512];
  switch (d.code) {
    case Diagnostic::Code::misfit:
      std::snprintf(text, sizeof text, "the %s miss the calibrated model by %.1f times %s (RMS)", measured_name(d.measured),
                    d.ratio, noise_model_name(d.measured));
      break;
    case Diagnostic::Code::misfit_frames:
      std::snprintf(text, sizeof text,
                    "%d of %d frames have over a quarter of their %s far off the calibrated model (a systematic misfit, "
                    "not noise)",
                    d.count, d.of, measured_name(d.measured));
      break;
    case Diagnostic::Code::move_off_map:
      std::snprintf(text, sizeof text,
                    "frame %d: its %s pulse %.6g us disagrees with the turn its corners show, %.3g deg off the map the "
                    "other %d moves give (%.0f times their scatter): left out of the %s servo's map (it still fits the "
                    "axes); check frames.csv for a mistyped pulse, or whether the servo followed",
                    d.frame, to_string(d.servo), d.pulse_us, rad_to_deg(std::abs(d.miss_rad)), d.count, d.ratio,
                    to_string(d.servo));
      break;
    case Diagnostic::Code::map_still_off:
      std::snprintf(text, sizeof text,
                    "the %s servo's map still misses a move by over %.0f times the others' scatter after %d were left "
                    "out: the servo does not follow one map over these pulses (is it slipping, or were pulses recorded "
                    "wrongly?)",
                    to_string(d.servo), d.ratio, d.count);
      break;
    case Diagnostic::Code::held_camera_did_not_converge:
      return d.detail +
             "; with the camera held, intrinsics that do not fit the images keep it from converging, so this is the "
             "rigid fit's result (3D corners)";
  }
  return text;
}

namespace detail {

void add_diagnostic(Result& result, const Diagnostic& diagnostic) {
  result.diagnostics.push_back(diagnostic);
  result.warnings.push_back(describe(diagnostic));
}

}  // namespace detail
}  // namespace pantilt::calib
