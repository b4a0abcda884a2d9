// format_summary() (calibration_summary.hpp).
#include "pantilt/report/calibration_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "pantilt/core/units.hpp"

namespace pantilt::report {

std::string format_summary(const calib::Result& r, const calib::Input& input) {
  std::ostringstream s;
  char line[256];
  std::snprintf(line, sizeof line, "method %s: %d frames, %d corners, RMS residual %.3f mm, %d outlier corners, %d outlier frames",
                calib::to_string(r.method), r.frames_used, r.corners_used, r.rms_residual_mm, r.outlier_corners,
                r.outlier_frames);
  s << line;
  if (r.reduced_chi_square > 0.0) {
    std::snprintf(line, sizeof line, ", reduced chi-square %.2f", r.reduced_chi_square);
    s << line;
  }
  s << "\n";
  if (r.outlier_frames > 0) {
    // Named, with their outliers: which frames to look at (the first ten).
    s << "outlier frames (more than a quarter of their corners):";
    int named = 0;
    for (std::size_t k = 0; k < r.frames.size() && k < input.frames.size(); ++k) {
      if (!r.frames[k].outlier_frame) continue;
      if (named++ == 10) {
        s << " ...";
        break;
      }
      s << " " << r.frames[k].frame << " (" << r.frames[k].outliers << " of " << input.frames[k].corners.size() << ")";
    }
    s << "\n";
  }
  const bool depths = std::any_of(input.frames.begin(), input.frames.end(), [](const calib::Frame& f) {
    return std::any_of(f.corners.begin(), f.corners.end(), [](const calib::CornerMeasurement& m) { return std::isfinite(m.depth_m); });
  });
  const calib::NoiseWeighting noise = calib::noise_weighting(input, r);
  s << "noise: " << calib::to_string(noise);
  if (r.learned_noise && noise == calib::NoiseWeighting::own_covariances) {
    std::snprintf(line, sizeof line, " (PnP), their pixel noise learned from the poses' reprojection: %.4f +- %.4f px",
                  r.learned_noise->components.lateral_px, r.learned_noise->sigma.lateral_px);
    s << line;
  } else if (r.learned_noise && r.method == calib::Method::bundle) {
    // The pixel fit's own: the detector's noise in pixels, the depths' where measured.
    const calib::NoiseComponents& c = r.learned_noise->components;
    const calib::NoiseComponents& e = r.learned_noise->sigma;
    std::snprintf(line, sizeof line, " from the pixel fit's residuals (%d fits):\n       pixels %.4f +- %.4f px",
                  r.learned_noise->fits, c.lateral_px, e.lateral_px);
    s << line;
    if (std::isfinite(input.image_pixel_sigma_px)) {
      std::snprintf(line, sizeof line, " (the images' noise predicts %.4f px)", input.image_pixel_sigma_px);
      s << line;
    }
    if (depths) {
      std::snprintf(line, sizeof line, ", depth %.3f +- %.3f mm and %.3f +- %.3f mm/m^2 z^2", c.depth_m * 1e3, e.depth_m * 1e3,
                    c.depth_per_m2 * 1e3, e.depth_per_m2 * 1e3);
      s << line;
    }
  } else if (r.learned_noise) {
    const calib::NoiseComponents& c = r.learned_noise->components;
    const calib::NoiseComponents& e = r.learned_noise->sigma;
    std::snprintf(line, sizeof line,
                  " from the residuals (%d fits):\n       lateral %.3f +- %.3f px and %.3f +- %.3f mm, depth %.3f +- %.3f mm "
                  "and %.3f +- %.3f mm/m^2 z^2",
                  r.learned_noise->fits, c.lateral_px, e.lateral_px, c.lateral_m * 1e3, e.lateral_m * 1e3, c.depth_m * 1e3,
                  e.depth_m * 1e3, c.depth_per_m2 * 1e3, e.depth_per_m2 * 1e3);
    s << line;
  } else if (r.noise == calib::NoiseModel::Kind::learned) {
    s << " (their scale from the residuals)";
  }
  s << "\n";
  if (!depths && std::isfinite(input.image_pixel_sigma_px)) {
    // Without depth the images tell the rig's shape, not its size: a board twice as large
    // twice as far looks the same. What the fit cannot test, it says it rests on. (Corners
    // from corners.csv do not say whether a depth camera measured them: no line.)
    std::snprintf(line, sizeof line,
                  "scale: from rig.yaml's board.square_m (%.2f mm) alone: without depth nothing measures it, and the "
                  "axes' offsets and every distance scale with it (measure the printed squares)\n",
                  input.rig.board.square_m * 1e3);
    s << line;
  }
  const auto joint = [&](const char* name, const RotationAxis& axis, const ServoMap& servo, const ServoMap& nominal,
                         const calib::JointUncertainty& u, const Eigen::Vector3d& ideal) {
    const Eigen::Vector3d& n = axis.direction();
    const double from_ideal = rad_to_deg(line_angle_rad(axis, ideal));
    const bool estimated = std::isfinite(u.direction_deg);
    std::snprintf(line, sizeof line, "%-5s direction (%+.5f, %+.5f, %+.5f), %.3f deg from the camera's %s axis", name, n.x(),
                  n.y(), n.z(), from_ideal, ideal.x() != 0 ? "x" : "y");
    s << line;
    if (estimated) {
      std::snprintf(line, sizeof line, " (1-sigma %.4f deg)", u.direction_deg);
      s << line;
    }
    std::snprintf(line, sizeof line, "\n      passes %.1f mm from the optical centre, closest at (%+.1f, %+.1f, %+.1f) mm", axis.point().norm() * 1e3,
                  axis.point().x() * 1e3, axis.point().y() * 1e3, axis.point().z() * 1e3);
    s << line;
    if (estimated) {
      std::snprintf(line, sizeof line, " (1-sigma %.2f mm)", u.point_mm);
      s << line;
    }
    const double gain_change = 100.0 * (servo.gain_rad_per_us() / nominal.gain_rad_per_us() - 1.0);
    std::snprintf(line, sizeof line, "\n      servo %.5f deg/us at rest, %+.2f %% against nominal", rad_to_deg(servo.gain_rad_per_us()),
                  gain_change);
    s << line;
    if (std::isfinite(u.gain_pct)) {
      std::snprintf(line, sizeof line, " (1-sigma %.3f %%), backlash %.2f us", u.gain_pct, servo.backlash_us());
      s << line;
      if (u.settle_deg > 0.0) {
        std::snprintf(line, sizeof line, ", settles within %.3f deg (1-sigma, move to move)", u.settle_deg);
        s << line;
      }
      if (!servo.curve().empty()) {
        const double at_us = servo.bend_extreme().first;
        std::snprintf(line, sizeof line, "\n      bends from a line by %.3f deg (1-sigma %.3f) at %.0f us: a %zu-term curve over %.0f..%.0f us",
                      u.bend_deg, u.bend_sigma_deg, at_us, servo.curve().coefficients_rad.size(), servo.calibrated_low_us(),
                      servo.calibrated_high_us());
        s << line;
      }
      // An S-bend beyond 3 of its sigmas: the map goes on straight beyond the sweep, the servo
      // does not.
      if (u.sweep_s_bend_sigma_deg > 0.0 && std::abs(u.sweep_s_bend_deg) > 3 * u.sweep_s_bend_sigma_deg &&
          std::isfinite(servo.calibrated_low_us())) {
        const double far_us = servo.rest_us() - servo.calibrated_low_us() > servo.calibrated_high_us() - servo.rest_us()
                                  ? servo.calibrated_low_us()
                                  : servo.calibrated_high_us();
        std::snprintf(line, sizeof line,
                      "\n      its sweep shows an S-bend of %.3f deg (1-sigma %.3f) at %.0f us, which grows as the cube of the",
                      std::abs(u.sweep_s_bend_deg), u.sweep_s_bend_sigma_deg, far_us);
        s << line;
        std::snprintf(line, sizeof line,
                      "\n      distance from rest: aims beyond %.0f..%.0f us may miss by far more than a bow would (their"
                      "\n      predicted error counts it; a board station there measures it)",
                      servo.calibrated_low_us(), servo.calibrated_high_us());
        s << line;
      }
    } else {
      s << " (not estimated: the " << calib::to_string(r.method) << " method takes the angles as commanded)";
    }
    s << "\n";
  };
  joint("pan", r.model.pan_axis, r.model.pan_servo, input.rig.pan_servo, r.pan, Eigen::Vector3d::UnitY());
  joint("tilt", r.model.tilt_axis, r.model.tilt_servo, input.rig.tilt_servo, r.tilt, Eigen::Vector3d::UnitX());
  if (r.method == calib::Method::bundle) {
    const PinholeCamera& c = r.model.camera;
    std::snprintf(line, sizeof line, "pixels RMS residual %.3f px; camera fx %.2f, fy %.2f, cx %.2f, cy %.2f px, k1 %+.4f, k2 %+.4f",
                  r.rms_residual_px, c.fx, c.fy, c.cx, c.cy, c.distortion[0], c.distortion[1]);
    s << line;
    if (r.camera) {
      std::snprintf(line, sizeof line, " (refined; 1-sigma fx %.2f, fy %.2f, cx %.2f, cy %.2f px)", r.camera->fx_px,
                    r.camera->fy_px, r.camera->cx_px, r.camera->cy_px);
      s << line;
      const ProjectionUncertainty& p = r.camera->projection;
      if (std::isfinite(p.rms_px)) {
        std::snprintf(line, sizeof line,
                      "\n      projection uncertainty %.3f px RMS over the image, %.3f px at worst (%.0f, %.0f)", p.rms_px,
                      p.max_px, p.worst_pixel.x(), p.worst_pixel.y());
        s << line;
      }
      // Advice where more frames would help by more than a third (placement_forecast.hpp).
      const std::optional<calib::PlacementForecast>& more = r.camera->with_placements;
      const double point_now_mm = calib::point_sigma_mm(r);
      const double direction_now_deg = calib::direction_sigma_deg(r);
      const auto helps = [&](const auto& forecast) {
        return forecast->projection_rms_px < p.rms_px / 1.5 || forecast->point_mm < point_now_mm / 1.5 ||
               forecast->direction_deg < direction_now_deg / 1.5;
      };
      if (more && helps(more)) {
        char advice[640];
        std::snprintf(advice, sizeof advice,
                      "\n      from one board placement: %d more (distance factor:turn deg %s, %d frames; live: "
                      "pt_calibrate --placements %d, which says how near) would bring it to about %.3f px, "
                      "the axes' points from %.2f to %.2f mm and their directions from %.4f to %.4f deg (1-sigma, "
                      "forecast from this fit)",
                      more->count, more->placements.c_str(), more->frames, more->count, more->projection_rms_px,
                      point_now_mm, more->point_mm, direction_now_deg, more->direction_deg);
        s << advice;
      }
      const std::optional<calib::DiagonalForecast>& diagonal = r.camera->with_diagonals;
      if (diagonal && helps(diagonal)) {
        char advice[640];
        std::snprintf(advice, sizeof advice,
                      "\n      or at this placement: %d diagonal poses (%d frames more; live: pt_calibrate --mixed-frames "
                      "%d) would bring it to about %.3f px, the axes' points from %.2f to %.2f mm and their "
                      "directions from %.4f to %.4f deg",
                      diagonal->poses, diagonal->frames, diagonal->poses, diagonal->projection_rms_px, point_now_mm,
                      diagonal->point_mm, direction_now_deg, diagonal->direction_deg);
        s << advice;
      }
    } else {
      s << " (as given)";
    }
    s << "\n";
  }
  return s.str();
}

}  // namespace pantilt::report
