// describe() (diagnostics.hpp): each finding in words, without what to do about it in any one
// interface's terms (pipeline/diagnostics.cpp adds that).
#include "pantilt/calib/diagnostics.hpp"

#include <cmath>
#include <cstdio>

#include "internal.hpp"
#include "pantilt/core/units.hpp"

namespace pantilt::calib {

const char* to_string(Servo servo) { return servo == Servo::pan ? "pan" : "tilt"; }

const char* to_string(HeldQuantity quantity) {
  switch (quantity) {
    case HeldQuantity::focal_length: return "focal length";
    case HeldQuantity::principal_point: return "principal point";
    case HeldQuantity::radial_distortion: return "radial distortion";
    case HeldQuantity::tangential_distortion: return "tangential distortion";
    case HeldQuantity::k3: return "k3";
    case HeldQuantity::square_size: return "square size";
    case HeldQuantity::rest_pulse: return "rest pulse";
  }
  return "?";
}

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

/// A held quantity's finding: how far off it looks, what the data give it and what the fit had.
std::string held_quantity_off(const Diagnostic& d) {
  char text[512];
  const double share = 100 * d.ratio;
  const auto value = [&](std::size_t i) { return i < d.suggested.size() ? d.suggested[i] : 0.0; };
  const auto given = [&](std::size_t i) { return i < d.given.size() ? d.given[i] : 0.0; };
  const auto sigma = [&](std::size_t i) { return i < d.sigma.size() ? d.sigma[i] : 0.0; };
  switch (d.quantity) {
    case HeldQuantity::focal_length: {
      // The larger of fx's and fy's changes; where they differ, which one (a mistyped value).
      const double change_x = 100 * (given(0) / value(0) - 1);
      const double change_y = 100 * (given(1) / value(1) - 1);
      const bool y = std::abs(change_y) > std::abs(change_x);
      const double change = y ? change_y : change_x;
      const double other = std::abs(y ? change_x : change_y);
      const char* which = std::abs(change_x - change_y) < 0.5 ? ""
                          : other < 0.5 ? (y ? " (fy; fx about as the data give it)" : " (fx; fy about as the data give it)")
                                        : (y ? " (fy; fx less)" : " (fx; fy less)");
      std::snprintf(text, sizeof text,
                    "the focal length looks %.1f %% %s%s: the data give fx %.1f, fy %.1f px where the camera has %.1f, %.1f "
                    "(freed, it takes up %.0f %% of the residuals)",
                    std::abs(change), change > 0 ? "long" : "short", which, value(0), value(1), given(0), given(1), share);
      break;
    }
    case HeldQuantity::principal_point:
      std::snprintf(text, sizeof text,
                    "the principal point looks %.1f px off: the data give cx %.1f, cy %.1f px where the camera has %.1f, "
                    "%.1f (freed, it takes up %.0f %% of the residuals)",
                    std::hypot(value(0) - given(0), value(1) - given(1)), value(0), value(1), given(0), given(1), share);
      break;
    case HeldQuantity::radial_distortion:
    case HeldQuantity::tangential_distortion: {
      const bool radial = d.quantity == HeldQuantity::radial_distortion;
      const int digits = radial ? 4 : 5;
      std::snprintf(text, sizeof text,
                    "the lens' %s distortion looks wrong or left out: the data give %s %+.*f, %s %+.*f where the camera "
                    "has %+.*f, %+.*f (freed, it takes up %.0f %% of the residuals)",
                    radial ? "radial" : "tangential", radial ? "k1" : "p1", digits, value(0), radial ? "k2" : "p2", digits,
                    value(1), digits, given(0), digits, given(1), share);
      break;
    }
    case HeldQuantity::k3:
      std::snprintf(text, sizeof text,
                    "the lens needs k3, the fifth distortion term: the data give k3 %+.4f where the camera has %+.4f "
                    "(freed, it takes up %.0f %% of the residuals)",
                    value(0), given(0), share);
      break;
    case HeldQuantity::rest_pulse:
      std::snprintf(text, sizeof text,
                    "the %s servo's moves turn from %.1f us (1-sigma %.1f), not from the rest pulse %.1f us: every move's "
                    "angle is %.3f deg off the map through rest (freed, the rest takes up %.0f %% of the map's residuals)",
                    to_string(d.servo), value(0), sigma(0), given(0), rad_to_deg(d.miss_rad), share);
      break;
    case HeldQuantity::square_size: {
      const double change = 100 * (value(0) / given(0) - 1);
      std::snprintf(text, sizeof text,
                    "the board's squares look %.1f %% %s than the %.1f mm given: the data give %.2f mm%s%s (freed, their "
                    "size takes up %.0f %% of the residuals)",
                    std::abs(change), change > 0 ? "larger" : "smaller", given(0) * 1e3, value(0) * 1e3,
                    d.detail.empty() ? "" : "; ", d.detail.c_str(), share);
      break;
    }
  }
  return text;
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
    case Diagnostic::Code::axes_crossed:
      std::snprintf(text, sizeof text,
                    "the pan axis lies %.0f deg from the camera's y axis and the tilt axis %.0f deg from its x axis: the "
                    "camera is mounted on its side, or the servos' channels are swapped (the pan pulses turning the servo "
                    "that carries the camera); the model takes the pan servo to carry the tilt one, %s",
                    d.suggested.size() > 0 ? d.suggested[0] : 0.0, d.suggested.size() > 1 ? d.suggested[1] : 0.0,
                    d.count > 0 ? "which the diagonal poses test (their moves off the map or a misfit say the channels are swapped)"
                                : "and without diagonal poses (both servos off rest) nothing here tests that");
      break;
    case Diagnostic::Code::held_camera_did_not_converge:
      if (!d.detail.empty()) {
        return d.detail + "; with the camera held, so this is the rigid fit's result (3D corners)";
      }
      std::snprintf(text, sizeof text,
                    "the pixel fit stopped after %d iterations without converging: with the camera held, intrinsics "
                    "that do not fit the images keep it crawling; the result is where it stopped",
                    d.count);
      break;
    case Diagnostic::Code::noise_beyond_images:
      std::snprintf(text, sizeof text,
                    "the corners' pixels miss the calibrated model by %.3g px (RMS a coordinate), %.0f times what the "
                    "images' own noise predicts for them (%.3g px): a misfit, not noise; something the calibration holds "
                    "is wrong",
                    d.learned, d.ratio, d.predicted);
      break;
    case Diagnostic::Code::held_quantity_off:
      return held_quantity_off(d);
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
