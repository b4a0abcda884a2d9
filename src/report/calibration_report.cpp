// draw_calibration_report(): the rest image (scaled to the left panel) with the corners, the
// projected sweep arcs of five corners (the board's four outer corners and its centre) over
// the observed positions, the two axes' projections; on the right the per-frame RMS bars and
// the residual histogram; below, the summary and the axes' views; at the bottom the image's
// coverage by the sweep's corners with their residual vectors, magnified, and beside it each
// servo's recovered angles and fitted map less its tangent at rest.
#include "pantilt/report/calibration_report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <unistd.h>

#include "pantilt/core/error.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/core/units.hpp"
#include "pantilt/io/atomic_file.hpp"

namespace pantilt::report {

namespace {

const cv::Scalar kPan(40, 120, 255);    // orange (BGR)
const cv::Scalar kTilt(255, 160, 40);   // blue
const cv::Scalar kCorner(60, 220, 60);  // green
const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kPaper(250, 250, 250);
constexpr int kWidth = 1600;
constexpr int kImageWidth = 960;
constexpr int kTop = 56;  // the title and the verdict above the panels
constexpr int kNoiseHeight = 360;  ///< the panel of the residuals along and across the rays

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kSmallest = 0.32;  ///< the smallest scale a line is shrunk to before it is cut

/// The ink box of `line` drawn at `scale` with its baseline's left end at `at`.
cv::Rect text_box(const std::string& line, cv::Point at, double scale) {
  int baseline = 0;
  const cv::Size size = cv::getTextSize(line, kFont, scale, 1, &baseline);
  return {at.x, at.y - size.height, size.width, size.height + baseline};
}

/// The canvas and where everything on it went (ReportLayout): every text is drawn through
/// text(), which keeps it inside its region.
struct Page {
  cv::Mat canvas;
  ReportLayout layout;

  int region(const std::string& name, const cv::Rect& box) {
    layout.regions.push_back({name, box});
    return int(layout.regions.size()) - 1;
  }
  void plot(const cv::Rect& box) {
    cv::rectangle(canvas, box, kInk, 1);
    layout.plots.push_back(box);
  }
  /// Draws `line` in region `r` with its baseline at `at`, `anchor` of its width there (0 its
  /// left end, 0.5 its middle, 1 its right end): moved inside the region when it would
  /// start before it, shrunk (down to kSmallest) and then cut with "..." when it would run
  /// past its right edge.
  void text(int r, std::string line, cv::Point at, double scale = 0.5, const cv::Scalar& colour = kInk,
            double anchor = 0.0) {
    const cv::Rect& room = layout.regions[std::size_t(r)].box;
    const auto placed = [&](double s) {
      const cv::Rect box = text_box(line, at, s);
      cv::Point p(at.x - int(std::lround(anchor * box.width)), at.y);
      p.x = std::max(p.x, room.x + 2);
      return p;
    };
    cv::Point p = placed(scale);
    while (text_box(line, p, scale).br().x > room.br().x - 2 && scale > kSmallest) {
      scale = std::max(kSmallest, scale - 0.02);
      p = placed(scale);
    }
    while (text_box(line, p, scale).br().x > room.br().x - 2 && line.size() > 4) {
      line = line.substr(0, line.size() - (line.size() > 3 && line.compare(line.size() - 3, 3, "...") == 0 ? 4 : 1)) + "...";
      p = placed(scale);
    }
    cv::putText(canvas, line, p, kFont, scale, colour, 1, cv::LINE_AA);
    layout.texts.push_back({line, text_box(line, p, scale), r});
  }
};

/// Ticks every 1, 2 or 5 times a power of ten over lo..hi, at least about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return ticks;
  const double raw = (hi - lo) / std::max(1, count);
  const double decade = std::pow(10.0, std::floor(std::log10(raw)));
  double step = decade;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * decade;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + step * 1e-9; t += step) ticks.push_back(std::abs(t) < step * 1e-9 ? 0.0 : t);
  return ticks;
}

std::string tick_label(double value) {
  char label[32];
  std::snprintf(label, sizeof label, "%g", value);
  return label;
}

/// Ticks and their labels on a chart's left side (`vertical`) or bottom: `position` maps a
/// value to the pixel along the axis; labels that would crowd the one before are left out.
void axis_ticks(Page& page, int r, const cv::Rect& plot, bool vertical, const std::vector<double>& ticks,
                const std::function<int(double)>& position, const std::function<std::string(double)>& label = tick_label) {
  int last = std::numeric_limits<int>::min();
  for (const double t : ticks) {
    const int at = position(t);
    if (vertical) {
      if (at < plot.y - 1 || at > plot.br().y + 1) continue;
      cv::line(page.canvas, cv::Point(plot.x - 4, at), cv::Point(plot.x, at), kInk, 1);
      if (last != std::numeric_limits<int>::min() && std::abs(last - at) < 16) continue;
      page.text(r, label(t), cv::Point(plot.x - 6, at + 4), 0.38, kInk, 1.0);
      last = at;
    } else {
      if (at < plot.x - 1 || at > plot.br().x + 1) continue;
      cv::line(page.canvas, cv::Point(at, plot.br().y), cv::Point(at, plot.br().y + 4), kInk, 1);
      const std::string text = label(t);
      const int half = text_box(text, {0, 0}, 0.38).width / 2 + 4;
      if (at - half < last) continue;
      page.text(r, text, cv::Point(at, plot.br().y + 16), 0.38, kInk, 0.5);
      last = at + half;
    }
  }
}

/// The left panel: the rest image scaled by `scale` with corners, arcs and axes.
void draw_image_panel(Page& page, int r, const calib::Input& input, const calib::Result& result, const cv::Mat& rest_image,
                      double scale) {
  const PinholeCamera& camera = result.model.camera;
  cv::Mat image;
  if (rest_image.empty()) {
    image = cv::Mat(camera.height, camera.width, CV_8UC3, cv::Scalar(200, 200, 200));
  } else {
    image = rest_image.clone();
  }
  cv::Mat scaled;
  cv::resize(image, scaled, cv::Size(), scale, scale, cv::INTER_AREA);
  cv::Mat panel = page.canvas(cv::Rect(0, kTop, scaled.cols, scaled.rows));
  scaled.copyTo(panel);
  const auto to_panel = [&](const Eigen::Vector2d& pixel) {
    return cv::Point2d((pixel.x() + 0.5) * scale - 0.5, (pixel.y() + 0.5) * scale - 0.5);
  };
  const auto inside = [&](const Eigen::Vector2d& p) {
    return p.allFinite() && p.x() > -camera.width && p.x() < 2 * camera.width && p.y() > -camera.height &&
           p.y() < 2 * camera.height;
  };
  const SweepSplit sweeps = split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us());
  if (sweeps.rest < 0) return;
  const calib::Frame* rest = &input.frames[std::size_t(sweeps.rest)];
  std::map<std::pair<int, int>, Eigen::Vector3d> world;
  for (const calib::CornerMeasurement& c : rest->corners) {
    world[{c.row, c.col}] = c.camera_m;
    cv::circle(panel, to_panel(camera.project(c.camera_m)), 3, kCorner, 1, cv::LINE_AA);
  }
  // Five corners' trajectories: the calibrated model swept over each sweep's angles (line),
  // and where the corner was measured in each frame of the sweep (dots).
  const int last_row = input.rig.board.rows - 1;
  const int last_col = input.rig.board.cols - 1;
  const std::pair<int, int> chosen[] = {{0, 0}, {0, last_col}, {last_row, 0}, {last_row, last_col}, {last_row / 2, last_col / 2}};
  for (const bool pan : {true, false}) {
    const std::vector<int>& frames = pan ? sweeps.pan : sweeps.tilt;
    if (frames.empty()) continue;
    const ServoMap& servo = pan ? result.model.pan_servo : result.model.tilt_servo;
    double low = 0.0;
    double high = 0.0;
    for (const int k : frames) {
      const calib::Frame& f = input.frames[std::size_t(k)];
      const double angle = servo.angle_rad(pan ? f.pan_us : f.tilt_us);
      low = std::min(low, angle);
      high = std::max(high, angle);
    }
    const cv::Scalar& colour = pan ? kPan : kTilt;
    for (const auto& corner : chosen) {
      const auto found = world.find(corner);
      if (found == world.end()) continue;
      std::vector<cv::Point> arc;
      for (int i = 0; i <= 100; ++i) {
        const double angle = low + (high - low) * i / 100.0;
        const Eigen::Vector3d seen =
            result.model.camera_from_world(found->second, pan ? angle : 0.0, pan ? 0.0 : angle);
        const Eigen::Vector2d pixel = camera.project(seen);
        if (seen.z() > 0 && inside(pixel)) arc.push_back(to_panel(pixel));
      }
      cv::polylines(panel, arc, false, colour, 2, cv::LINE_AA);
      for (const int k : frames) {
        for (const calib::CornerMeasurement& c : input.frames[std::size_t(k)].corners) {
          if (c.row != corner.first || c.col != corner.second) continue;
          cv::circle(panel, to_panel(camera.project(c.camera_m)), 3, kInk, cv::FILLED, cv::LINE_AA);
        }
      }
    }
  }
  page.text(r, "rest frame: corners (green); fitted sweeps of five corners (pan orange, tilt blue) over the observed (dots)",
            cv::Point(8, kTop + scaled.rows - 10), 0.42, kInk);
}

/// 1, 2 or 5 times a power of ten, the nearest at or below `x` (> 0).
double round_down_125(double x) {
  const double decade = std::pow(10.0, std::floor(std::log10(x)));
  for (const double step : {5.0, 2.0}) {
    if (x >= step * decade) return step * decade;
  }
  return decade;
}

/// The image's coverage: every corner of the sweep where it was seen (pan sweep orange, tilt
/// blue, diagonal poses green, rest black) and its residual against the model as a vector
/// from there, magnified so that the 99th percentile is 3 % of the image's width: a lens or
/// intrinsics that do not fit show as a pattern (radial, towards the corners), noise as
/// scatter. Under them, a refined camera's projection uncertainty as a shade.
void draw_coverage(Page& page, const calib::Input& input, const calib::Result& result, const cv::Point& at,
                   double scale) {
  const PinholeCamera& camera = result.model.camera;
  const cv::Rect area(at.x, at.y, int(std::lround(camera.width * scale)), int(std::lround(camera.height * scale)));
  const int r = page.region("coverage", area);
  cv::Mat& canvas = page.canvas;
  cv::rectangle(canvas, area, cv::Scalar(235, 235, 235), cv::FILLED);
  // A refined camera's projection uncertainty (its 1-sigma map over the image) as the shade:
  // the panel's grey at the map's best, red at its worst; where the corners are thin it shows.
  const Eigen::MatrixXd* sigma = result.camera && result.camera->projection.sigma_px.size() > 1 &&
                                         result.camera->projection.max_px > 0
                                     ? &result.camera->projection.sigma_px
                                     : nullptr;
  if (sigma != nullptr) {
    const Eigen::Index rows = sigma->rows();
    const Eigen::Index cols = sigma->cols();
    const double worst = result.camera->projection.max_px;
    const double best = sigma->minCoeff();
    for (int y = 0; y < area.height; ++y) {
      const double gy = double(y) / std::max(1, area.height - 1) * double(rows - 1);
      const Eigen::Index j = std::min<Eigen::Index>(Eigen::Index(gy), rows - 2);
      for (int x = 0; x < area.width; ++x) {
        const double gx = double(x) / std::max(1, area.width - 1) * double(cols - 1);
        const Eigen::Index i = std::min<Eigen::Index>(Eigen::Index(gx), cols - 2);
        const double fy = gy - double(j);
        const double fx = gx - double(i);
        const double value = (1 - fy) * ((1 - fx) * (*sigma)(j, i) + fx * (*sigma)(j, i + 1)) +
                             fy * ((1 - fx) * (*sigma)(j + 1, i) + fx * (*sigma)(j + 1, i + 1));
        const double t = worst > best ? std::clamp((value - best) / (worst - best), 0.0, 1.0) : 0.0;
        canvas.at<cv::Vec3b>(area.y + y, area.x + x) =
            cv::Vec3b(cv::saturate_cast<uchar>(235 - 115 * t), cv::saturate_cast<uchar>(235 - 115 * t), 235);
      }
    }
  }
  cv::rectangle(canvas, area, kInk, 1);
  std::vector<double> lengths;
  for (const calib::FrameResidual& f : result.frames) {
    for (const Eigen::Vector2d& residual : f.corner_residual_px) lengths.push_back(residual.norm());
  }
  if (lengths.empty()) return;
  std::sort(lengths.begin(), lengths.end());
  const double p99 = lengths[std::min(lengths.size() - 1, std::size_t(0.99 * double(lengths.size())))];
  const double magnify = p99 > 0 ? round_down_125(0.03 * camera.width / p99) : 1.0;
  const SweepSplit sweeps = split_sweeps(input.frames, input.rig.pan_servo.rest_us(), input.rig.tilt_servo.rest_us());
  std::vector<cv::Scalar> colour(input.frames.size(), cv::Scalar(60, 170, 60));  // diagonal (mixed)
  for (const int k : sweeps.pan) colour[std::size_t(k)] = kPan;
  for (const int k : sweeps.tilt) colour[std::size_t(k)] = kTilt;
  if (sweeps.rest >= 0) colour[std::size_t(sweeps.rest)] = kInk;
  cv::Mat panel = canvas(area);
  const auto to_panel = [&](const Eigen::Vector2d& pixel) {
    return cv::Point2d((pixel.x() + 0.5) * scale - 0.5, (pixel.y() + 0.5) * scale - 0.5);
  };
  for (std::size_t k = 0; k < result.frames.size() && k < input.frames.size(); ++k) {
    const calib::FrameResidual& f = result.frames[k];
    for (std::size_t i = 0; i < f.corner_seen_px.size(); ++i) {
      const cv::Point2d from = to_panel(f.corner_seen_px[i]);
      cv::circle(panel, from, 1, colour[k], cv::FILLED, cv::LINE_AA);
      const Eigen::Vector2d tip = f.corner_seen_px[i] + magnify * f.corner_residual_px[i];
      cv::line(panel, from, to_panel(tip), kInk, 1, cv::LINE_AA);
    }
  }
  std::ostringstream caption;
  caption.precision(3);
  caption << "coverage: every corner seen (pan orange, tilt blue, diagonal green, rest black); residuals x" << magnify
          << " (99% below " << p99 << " px)";
  page.text(r, caption.str(), cv::Point(area.x + 8, area.y + area.height - 10), 0.42);
  if (sigma != nullptr) {
    std::ostringstream shade;
    shade.precision(3);
    shade << "shade: the camera's projection uncertainty (1-sigma), grey " << sigma->minCoeff() << " px to red "
          << result.camera->projection.max_px << " px (RMS " << result.camera->projection.rms_px << ")";
    page.text(r, shade.str(), cv::Point(area.x + 8, area.y + area.height - 28), 0.42);
  }
}

/// Each servo's map against the pulse, less its straight part (the tangent at rest, the grey
/// zero line): the recovered move angles as dots (one colour per board station; filled
/// arrived from below, rings from above), each at the pulse it settled at (backlash taken
/// off), and the fitted curve as a black line (on the zero line when the data chose a line);
/// the dots' distance from it is the residual. Pan above, tilt below.
void draw_servo_maps(Page& page, const calib::Result& result, const cv::Rect& area) {
  const int r = page.region("servo maps", area);
  cv::Mat& canvas = page.canvas;
  const cv::Scalar station_colour[] = {{170, 110, 30}, {40, 120, 255}, {60, 170, 60}, {160, 60, 160}, {40, 40, 200}};
  const int half = area.height / 2;
  for (int j = 0; j < 2; ++j) {
    const std::vector<calib::ServoSample>& samples = result.servo_samples[std::size_t(j)];
    const ServoMap& map = j == 0 ? result.model.pan_servo : result.model.tilt_servo;
    const calib::JointUncertainty& uncertainty = j == 0 ? result.pan : result.tilt;
    const cv::Rect plot(area.x + 60, area.y + j * half + 28, area.width - 80, half - 82);
    std::ostringstream title;
    title << (j == 0 ? "pan" : "tilt") << " servo: angle less the tangent at rest (mdeg) against the pulse";
    page.text(r, title.str(), cv::Point(plot.x - 50, plot.y - 10), 0.42);
    page.plot(plot);
    if (samples.empty()) continue;
    // Each move where it settled, and its angle less the tangent there (mdeg).
    const auto settled_us = [&](const calib::ServoSample& s) { return s.pulse_us - s.approach * map.backlash_us() / 2; };
    const auto off_tangent_mdeg = [&](double pulse_us, double angle_rad) {
      return rad_to_deg(angle_rad - map.gain_rad_per_us() * (pulse_us - map.rest_us())) * 1e3;
    };
    double low = HUGE_VAL;
    double high = -HUGE_VAL;
    double spread = 1e-9;
    double squares = 0.0;
    for (const calib::ServoSample& s : samples) {
      low = std::min(low, settled_us(s));
      high = std::max(high, settled_us(s));
      spread = std::max(spread, std::abs(off_tangent_mdeg(settled_us(s), s.angle_rad)));
      squares += s.residual_rad * s.residual_rad;
    }
    if (!(high > low)) high = low + 1.0;
    const double top = spread * 1.15;
    const auto at = [&](double pulse_us, double mdeg) {
      return cv::Point(plot.x + int((pulse_us - low) / (high - low) * plot.width),
                       plot.y + int((0.5 - mdeg / (2 * top)) * plot.height));
    };
    cv::line(canvas, at(low, 0.0), at(high, 0.0), cv::Scalar(150, 150, 150), 1);
    axis_ticks(page, r, plot, true, nice_ticks(-top, top, 4), [&](double mdeg) { return at(low, mdeg).y; });
    axis_ticks(page, r, plot, false, nice_ticks(low, high, 6), [&](double pulse) { return at(pulse, 0.0).x; });
    std::vector<cv::Point> curve;
    for (int i = 0; i <= 200; ++i) {
      const double pulse = low + (high - low) * i / 200;
      curve.push_back(at(pulse, off_tangent_mdeg(pulse, map.angle_rad(pulse))));
    }
    cv::polylines(canvas, curve, false, kInk, 1, cv::LINE_AA);
    for (const calib::ServoSample& s : samples) {
      const cv::Scalar& colour = station_colour[std::size_t(std::clamp(s.station, 0, 4))];
      cv::circle(canvas, at(settled_us(s), off_tangent_mdeg(settled_us(s), s.angle_rad)), 3, colour,
                 s.approach < 0 ? 1 : cv::FILLED, cv::LINE_AA);
    }
    char scale[200];
    if (map.curve().empty()) {
      std::snprintf(scale, sizeof scale, "+-%.3g mdeg, %.0f..%.0f us; a line (no curve chosen); residual RMS %.3g mdeg",
                    top, low, high, rad_to_deg(std::sqrt(squares / double(samples.size()))) * 1e3);
    } else {
      std::snprintf(scale, sizeof scale,
                    "+-%.3g mdeg, %.0f..%.0f us; %zu-term curve, bend %.3f +- %.3f deg; RMS %.3g mdeg", top, low,
                    high, map.curve().coefficients_rad.size(), uncertainty.bend_deg, uncertainty.bend_sigma_deg,
                    rad_to_deg(std::sqrt(squares / double(samples.size()))) * 1e3);
    }
    page.text(r, scale, cv::Point(plot.x - 50, plot.y + plot.height + 34), 0.42);
  }
  page.text(r, "colour: board station (0 blue, 1 orange, 2 green, ...); ring: arrived from above; line: fitted map",
            cv::Point(area.x + 10, area.y + area.height - 4), 0.42);
}

/// The verdict in words beside the title: good, or the finding that says most (a held quantity
/// named as a misfit's cause, else the first), and how many there are.
void draw_verdict(Page& page, int r, const calib::Result& result, cv::Point at) {
  if (result.warnings.empty()) {
    page.text(r, "verdict: good, nothing found wrong", at, 0.6, cv::Scalar(40, 140, 40));
    return;
  }
  std::size_t shown = 0;
  for (std::size_t i = 0; i < result.diagnostics.size() && i < result.warnings.size(); ++i) {
    if (result.diagnostics[i].code == calib::Diagnostic::Code::held_quantity_off) shown = i;
  }
  // Cut to the page's width by text(): report.txt has it whole.
  page.text(r, "verdict: look again (" + std::to_string(result.warnings.size()) + " warning" +
                   (result.warnings.size() > 1 ? "s" : "") + ", report.txt):", at, 0.6, cv::Scalar(30, 30, 200));
  page.text(r, result.warnings[shown], cv::Point(at.x, at.y + 20), 0.42, cv::Scalar(30, 30, 200));
}

/// Both axes where they pass the camera, in two orthographic views of the rest camera frame
/// (top: x right, z up the page; side: z right, y down), at least +-250 mm about the optical
/// centre and wide enough that each axis' point closest to the centre is in view (an axis far
/// from the camera, a calibration gone wrong, shows where it is): each axis as a line with that
/// point, the camera as a wedge.
void draw_axes_views(Page& page, const calib::Result& result, const cv::Rect& area) {
  const int r = page.region("axes", area);
  cv::Mat& canvas = page.canvas;
  double farthest = 0.0;
  for (const RotationAxis* axis : {&result.model.pan_axis, &result.model.tilt_axis}) {
    farthest = std::max(farthest, axis->point().cwiseAbs().maxCoeff());
  }
  const double kHalfRange = farthest * 1.2 <= 0.25 ? 0.25 : 0.25 * std::ceil(farthest * 1.2 / 0.25);
  const int size = std::max(40, std::min(area.width / 2 - 60, area.height - 64));
  for (int view = 0; view < 2; ++view) {
    const cv::Rect box(area.x + view * (area.width / 2) + 46, area.y + 22, size, size);
    page.plot(box);
    page.text(r, view == 0 ? "top view (x right, z forward)" : "side view (z right, y down)", cv::Point(box.x, box.y - 6),
              0.42);
    // (horizontal, vertical) of a point in this view, in pixels of the box.
    const auto to_box = [&](const Eigen::Vector3d& p) {
      const double h = view == 0 ? p.x() : p.z();
      const double v = view == 0 ? -p.z() : p.y();
      return cv::Point(box.x + int((h / kHalfRange + 1) * size / 2), box.y + int((v / kHalfRange + 1) * size / 2));
    };
    // Ticks in mm: across, x (top view) or z (side view); up the page, z (top) or y down (side).
    const std::vector<double> ticks_mm = nice_ticks(-kHalfRange * 1e3, kHalfRange * 1e3, 4);
    axis_ticks(page, r, box, false, ticks_mm, [&](double mm) { return box.x + int((mm / 1e3 / kHalfRange + 1) * size / 2); });
    axis_ticks(page, r, box, true, ticks_mm, [&](double mm) {
      return box.y + int(((view == 0 ? -mm : mm) / 1e3 / kHalfRange + 1) * size / 2);
    });
    const cv::Point centre = to_box(Eigen::Vector3d::Zero());
    const cv::Point forward = to_box(Eigen::Vector3d(0, 0, 0.04));
    cv::line(canvas, centre, forward, kInk, 2, cv::LINE_AA);
    cv::circle(canvas, centre, 3, kInk, cv::FILLED, cv::LINE_AA);
    cv::Mat clip = canvas(box);
    for (const bool pan : {true, false}) {
      const RotationAxis& axis = pan ? result.model.pan_axis : result.model.tilt_axis;
      const cv::Point offset(box.x, box.y);
      cv::line(clip, to_box(axis.point() - 2 * kHalfRange * axis.direction()) - offset,
               to_box(axis.point() + 2 * kHalfRange * axis.direction()) - offset, pan ? kPan : kTilt, 2, cv::LINE_AA);
      cv::circle(canvas, to_box(axis.point()), 4, pan ? kPan : kTilt, cv::FILLED, cv::LINE_AA);
    }
  }
  std::ostringstream legend;
  legend << "axes (pan orange, tilt blue), mm about the optical centre";
  if (kHalfRange > 0.25) legend << " (widened: an axis passes far from the camera)";
  page.text(r, legend.str(), cv::Point(area.x + 10, area.y + area.height - 4), 0.42);
}

/// A bar chart of the per-frame RMS (each bar under its dataset frame number; red: a frame
/// with outlier corners; the outlier frames named) and a histogram of the corner residuals,
/// in `area`.
void draw_residuals(Page& page, const calib::Result& result, const cv::Rect& area) {
  const int r = page.region("residuals", area);
  cv::Mat& canvas = page.canvas;
  const int half = area.height / 2;
  const cv::Rect bars(area.x + 50, area.y + 30, area.width - 70, half - 76);
  const cv::Rect histogram(area.x + 50, area.y + half + 30, area.width - 70, half - 80);
  double worst = 0.0;
  std::vector<double> corners;
  std::string outlier_frames;
  for (const calib::FrameResidual& f : result.frames) {
    worst = std::max(worst, f.rms_mm);
    corners.insert(corners.end(), f.corner_mm.begin(), f.corner_mm.end());
    if (f.outlier_frame) outlier_frames += (outlier_frames.empty() ? "" : ", ") + std::to_string(f.frame);
  }
  std::ostringstream title;
  title.precision(3);
  title << "RMS residual per frame (mm), max " << worst;
  page.text(r, title.str(), cv::Point(bars.x, bars.y - 10));
  page.plot(bars);
  const double top = worst > 0 ? worst * 1.1 : 1.0;
  const double width = double(bars.width) / double(std::max<std::size_t>(1, result.frames.size()));
  for (std::size_t k = 0; k < result.frames.size(); ++k) {
    const int h = int(bars.height * result.frames[k].rms_mm / top);
    const cv::Scalar colour = result.frames[k].outliers > 0 ? cv::Scalar(60, 60, 220) : cv::Scalar(120, 120, 120);
    cv::rectangle(canvas, cv::Point(bars.x + int(double(k) * width) + 1, bars.y + bars.height - h),
                  cv::Point(bars.x + int(double(k + 1) * width) - 1, bars.y + bars.height), colour, cv::FILLED);
  }
  axis_ticks(page, r, bars, true, nice_ticks(0.0, top, 4), [&](double mm) { return bars.y + bars.height - int(bars.height * mm / top); });
  std::vector<double> bar_index(result.frames.size());
  for (std::size_t k = 0; k < bar_index.size(); ++k) bar_index[k] = double(k);
  axis_ticks(
      page, r, bars, false, bar_index, [&](double k) { return bars.x + int((k + 0.5) * width); },
      [&](double k) { return std::to_string(result.frames[std::size_t(k)].frame); });
  page.text(r,
            "frame (the dataset's number; red: with outlier corners)" +
                (outlier_frames.empty() ? std::string() : "; outlier frames: " + outlier_frames),
            cv::Point(bars.x, bars.y + bars.height + 34), 0.42);

  if (corners.empty()) return;
  std::sort(corners.begin(), corners.end());
  const double p99 = corners[std::min(corners.size() - 1, std::size_t(0.99 * double(corners.size())))];
  const double range = p99 > 0 ? p99 * 1.05 : 1.0;
  constexpr int kBins = 40;
  std::vector<int> counts(kBins, 0);
  for (const double c : corners) counts[std::size_t(std::min(kBins - 1, int(c / range * kBins)))]++;
  const int tallest = *std::max_element(counts.begin(), counts.end());
  std::ostringstream label;
  label.precision(3);
  label << "corner residuals (mm): " << corners.size() << " corners, median " << corners[corners.size() / 2]
        << ", 99% below " << p99;
  page.text(r, label.str(), cv::Point(histogram.x, histogram.y - 10));
  page.plot(histogram);
  for (int b = 0; b < kBins; ++b) {
    const int h = int(histogram.height * double(counts[std::size_t(b)]) / std::max(1, tallest));
    cv::rectangle(canvas, cv::Point(histogram.x + b * histogram.width / kBins + 1, histogram.y + histogram.height - h),
                  cv::Point(histogram.x + (b + 1) * histogram.width / kBins - 1, histogram.y + histogram.height),
                  cv::Scalar(120, 120, 120), cv::FILLED);
  }
  axis_ticks(page, r, histogram, true, nice_ticks(0.0, double(std::max(1, tallest)), 4),
             [&](double n) { return histogram.y + histogram.height - int(histogram.height * n / std::max(1, tallest)); });
  axis_ticks(page, r, histogram, false, nice_ticks(0.0, range, 5),
             [&](double mm) { return histogram.x + int(histogram.width * mm / range); });
  page.text(r, "corners per bin against the residual (mm)", cv::Point(histogram.x, histogram.y + histogram.height + 34), 0.42);
}

/// The corners' residuals across and along their viewing rays against range, on a log scale
/// (faint dots: each residual's size; filled: the RMS in each of 12 bins of range), with the noise model's
/// sigma across and along the ray as lines: the weights the fit gave, against what the
/// residuals show.
void draw_noise(Page& page, const calib::Input& input, const calib::Result& result, const cv::Rect& area) {
  const int r = page.region("noise", area);
  cv::Mat& canvas = page.canvas;
  const cv::Rect plot(area.x + 70, area.y + 34, area.width - 100, area.height - 90);
  calib::NoiseModel model = input.noise;
  if (result.learned_noise) model.learned = result.learned_noise->components;
  const calib::NoiseWeighting noise = calib::noise_weighting(input, result);
  std::string title = "residuals across (blue) and along (orange) the viewing ray against range (mm), noise model: " + std::string(calib::to_string(noise));
  // Corners with their own covariances (PnP) have no model's curve to draw.
  const bool curves = noise != calib::NoiseWeighting::own_covariances;
  page.text(r, title, cv::Point(plot.x - 60, plot.y - 12), 0.45);
  page.plot(plot);
  struct Point {
    double range_m, across_mm, along_mm;
  };
  std::vector<Point> points;
  double near = HUGE_VAL;
  double far = 0.0;
  for (const calib::FrameResidual& f : result.frames) {
    for (std::size_t i = 0; i < f.corner_error_m.size(); ++i) {
      const Eigen::Vector3d& at = f.corner_camera_m[i];
      const Eigen::Vector3d u = at.normalized();
      const Eigen::Vector3d& e = f.corner_error_m[i];
      points.push_back({at.norm(), (e - e.dot(u) * u).norm() / std::sqrt(2.0) * 1e3, std::abs(e.dot(u)) * 1e3});
      near = std::min(near, at.norm());
      far = std::max(far, at.norm());
    }
  }
  if (points.empty()) return;
  if (!(far > near + 1e-3)) {
    near -= 0.05;
    far += 0.05;
  }
  // Each corner's sigma along its ray: the depth sigma stretched by range / z; across: per
  // direction. Curves at the board's direction (z / range as the corners' mean).
  double z_over_range = 0.0;
  for (const calib::FrameResidual& f : result.frames) {
    for (const Eigen::Vector3d& at : f.corner_camera_m) z_over_range += at.z() / at.norm() / double(points.size());
  }
  const auto sigma_along_mm = [&](double range) {
    const double z = range * z_over_range;
    return model.depth_sigma_m(z) / z_over_range * 1e3;
  };
  const auto sigma_across_mm = [&](double range) { return model.lateral_sigma_m(range * z_over_range) * 1e3; };
  double top = 0.0;
  constexpr int kBins = 12;
  std::array<double, kBins> across{}, along{};
  std::array<int, kBins> count{};
  for (const Point& p : points) {
    const int bin = std::clamp(int((p.range_m - near) / (far - near) * kBins), 0, kBins - 1);
    across[std::size_t(bin)] += p.across_mm * p.across_mm;
    along[std::size_t(bin)] += p.along_mm * p.along_mm;
    ++count[std::size_t(bin)];
  }
  for (int b = 0; b < kBins; ++b) {
    if (count[std::size_t(b)] == 0) continue;
    top = std::max({top, std::sqrt(along[std::size_t(b)] / count[std::size_t(b)]), std::sqrt(across[std::size_t(b)] / count[std::size_t(b)])});
  }
  // A pixel fit without depths (RGB only) has no depth sigma to draw.
  const bool depth_curve = curves && sigma_along_mm(far) > 0.0;
  double lowest = top;
  if (curves) {
    top = std::max({top, sigma_along_mm(far), sigma_along_mm(near), sigma_across_mm(far)});
    lowest = depth_curve ? std::min(sigma_across_mm(near), sigma_along_mm(near)) : sigma_across_mm(near);
  } else {
    for (const Point& p : points) lowest = std::min({lowest, std::max(p.across_mm, top * 1e-3), std::max(p.along_mm, top * 1e-3)});
  }
  top *= 3.0;
  // A log scale: the sigmas across and along a ray differ by ten times for a depth camera.
  const double bottom = std::max(lowest / 10.0, top * 1e-4);
  const auto at = [&](double range, double mm) {
    const double up = std::clamp(std::log(std::max(mm, bottom) / bottom) / std::log(top / bottom), 0.0, 1.0);
    return cv::Point(plot.x + int((range - near) / (far - near) * plot.width), plot.y + plot.height - int(up * plot.height));
  };
  // Ticks: decades (and 2 and 5 times them when few decades show) up the log scale, range in m.
  std::vector<double> levels;
  const bool few = std::log10(top / bottom) < 2.5;
  for (double decade = std::pow(10.0, std::floor(std::log10(bottom))); decade <= top; decade *= 10.0) {
    for (const double m : {1.0, 2.0, 5.0}) {
      if ((m == 1.0 || few) && decade * m >= bottom && decade * m <= top) levels.push_back(decade * m);
    }
  }
  axis_ticks(page, r, plot, true, levels, [&](double mm) { return at(near, mm).y; });
  axis_ticks(page, r, plot, false, nice_ticks(near, far, 8), [&](double range) { return at(range, bottom).x; });
  const cv::Scalar faint_pan(190, 215, 250), faint_tilt(250, 225, 190);
  for (std::size_t i = 0; i < points.size(); i += std::max<std::size_t>(1, points.size() / 4000)) {
    cv::circle(canvas, at(points[i].range_m, points[i].along_mm), 1, faint_pan, cv::FILLED);
    cv::circle(canvas, at(points[i].range_m, points[i].across_mm), 1, faint_tilt, cv::FILLED);
  }
  if (curves) {
    std::vector<cv::Point> along_curve, across_curve;
    for (int i = 0; i <= 100; ++i) {
      const double range = near + (far - near) * i / 100;
      along_curve.push_back(at(range, sigma_along_mm(range)));
      across_curve.push_back(at(range, sigma_across_mm(range)));
    }
    if (depth_curve) cv::polylines(canvas, along_curve, false, kPan, 2, cv::LINE_AA);
    cv::polylines(canvas, across_curve, false, kTilt, 2, cv::LINE_AA);
  }
  for (int b = 0; b < kBins; ++b) {
    if (count[std::size_t(b)] < 5) continue;
    const double range = near + (far - near) * (b + 0.5) / kBins;
    cv::circle(canvas, at(range, std::sqrt(along[std::size_t(b)] / count[std::size_t(b)])), 5, kPan, cv::FILLED, cv::LINE_AA);
    cv::circle(canvas, at(range, std::sqrt(across[std::size_t(b)] / count[std::size_t(b)])), 5, kTilt, cv::FILLED, cv::LINE_AA);
  }
  char scale[200];
  std::snprintf(scale, sizeof scale,
                "range %.2f..%.2f m; %.3g..%.3g mm, log scale; %sfilled dots: the residuals' RMS by range", near, far,
                bottom, top, curves ? "lines: the model's sigma; " : "");
  page.text(r, scale, cv::Point(plot.x, plot.y + plot.height + 34), 0.42);
}


/// The summary's lines wrapped at spaces to `width` pixels at `scale`, a wrapped line's rest
/// indented under its start.
std::vector<std::string> wrapped(const std::string& summary, int width, double scale) {
  std::vector<std::string> lines;
  std::istringstream stream(summary);
  for (std::string line; std::getline(stream, line);) {
    const std::size_t indent = std::min(line.find_first_not_of(' '), line.size()) + 2;
    std::string rest = line;
    while (text_box(rest, {0, 0}, scale).width > width) {
      // The last space that leaves the head within the width (past the indent), else the first.
      std::size_t cut = std::string::npos;
      for (std::size_t at = rest.find(' ', indent); at != std::string::npos; at = rest.find(' ', at + 1)) {
        if (text_box(rest.substr(0, at), {0, 0}, scale).width > width) break;
        cut = at;
      }
      if (cut == std::string::npos) cut = rest.find(' ', indent);
      if (cut == std::string::npos) break;
      lines.push_back(rest.substr(0, cut));
      rest = std::string(indent, ' ') + rest.substr(rest.find_first_not_of(' ', cut));
    }
    lines.push_back(rest);
  }
  return lines;
}

}  // namespace

std::vector<std::string> layout_problems(const ReportLayout& layout) {
  std::vector<std::string> problems;
  const cv::Rect page(0, 0, layout.size.width, layout.size.height);
  const auto describe = [](const cv::Rect& r) {
    return "(" + std::to_string(r.x) + ", " + std::to_string(r.y) + ", " + std::to_string(r.width) + " x " +
           std::to_string(r.height) + ")";
  };
  for (std::size_t i = 0; i < layout.regions.size(); ++i) {
    const ReportLayout::Region& a = layout.regions[i];
    if ((a.box & page) != a.box) problems.push_back("panel '" + a.name + "' " + describe(a.box) + " runs off the page");
    for (std::size_t j = i + 1; j < layout.regions.size(); ++j) {
      if ((a.box & layout.regions[j].box).area() > 0) {
        problems.push_back("panels '" + a.name + "' and '" + layout.regions[j].name + "' overlap");
      }
    }
  }
  for (std::size_t i = 0; i < layout.texts.size(); ++i) {
    const ReportLayout::Text& t = layout.texts[i];
    const ReportLayout::Region& own = layout.regions[std::size_t(t.region)];
    if ((t.box & page) != t.box) problems.push_back("'" + t.text + "' " + describe(t.box) + " runs off the page");
    if ((t.box & own.box) != t.box) {
      problems.push_back("'" + t.text + "' " + describe(t.box) + " runs out of its panel '" + own.name + "' " + describe(own.box));
    }
    for (std::size_t j = i + 1; j < layout.texts.size(); ++j) {
      if ((t.box & layout.texts[j].box).area() > 0) {
        problems.push_back("'" + t.text + "' " + describe(t.box) + " and '" + layout.texts[j].text + "' " +
                           describe(layout.texts[j].box) + " overlap");
      }
    }
    for (const cv::Rect& plot : layout.plots) {
      const cv::Rect common = t.box & plot;
      if (common.area() > 0 && common != t.box) problems.push_back("'" + t.text + "' " + describe(t.box) + " crosses a chart's frame " + describe(plot));
    }
  }
  return problems;
}

cv::Mat draw_calibration_report(const calib::Input& input, const calib::Result& result, const cv::Mat& rest_image,
                                const std::string& summary, ReportLayout* layout) {
  const PinholeCamera& camera = result.model.camera;
  const double scale = double(kImageWidth) / std::max(1, camera.width);
  const int image_height = int(std::lround(camera.height * scale));
  constexpr int kLine = 22;
  const std::vector<std::string> lines = wrapped(summary, kImageWidth - 24, 0.5);
  const int summary_height = std::max(kLine * int(lines.size()) + 10, 240);
  const int upper = std::max(image_height, 540);  // the image and the residuals
  const int lower = std::max(image_height, 400);  // the coverage and the servo maps
  const int height = kTop + upper + 10 + summary_height + 10 + lower + 10 + kNoiseHeight;
  Page page;
  page.canvas = cv::Mat(height, kWidth, CV_8UC3, kPaper);
  page.layout.size = page.canvas.size();
  const int title = page.region("title", cv::Rect(0, 0, kWidth, kTop));
  page.text(title, std::string("pantilt calibration report: method ") + calib::to_string(result.method), cv::Point(10, 27), 0.7);
  draw_verdict(page, title, result, cv::Point(520, 27));
  const int image = page.region("image", cv::Rect(0, kTop, kImageWidth, image_height));
  draw_image_panel(page, image, input, result, rest_image, scale);
  draw_residuals(page, result, cv::Rect(kImageWidth, kTop, kWidth - kImageWidth, upper));
  const int summary_top = kTop + upper + 10;
  draw_axes_views(page, result, cv::Rect(kImageWidth, summary_top, kWidth - kImageWidth, std::max(summary_height, 200)));
  const int text = page.region("summary", cv::Rect(0, summary_top, kImageWidth, summary_height));
  int y = summary_top + 20;
  for (const std::string& line : lines) {
    page.text(text, line, cv::Point(10, y), 0.5);
    y += kLine;
  }
  const int bottom = summary_top + std::max(summary_height, 200) + 10;
  draw_coverage(page, input, result, cv::Point(0, bottom), scale);
  draw_servo_maps(page, result, cv::Rect(kImageWidth, bottom, kWidth - kImageWidth, lower));
  draw_noise(page, input, result, cv::Rect(0, bottom + lower + 10, kWidth, kNoiseHeight));
  if (layout != nullptr) *layout = std::move(page.layout);
  return page.canvas;
}

void stage_calibration_report(io::AtomicWrites& writes, const std::filesystem::path& directory, const cv::Mat& report,
                              const std::string& summary) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw FileError(directory.string() + ": cannot create the report directory: " + error.message());
  std::vector<unsigned char> png;
  if (!cv::imencode(".png", report, png, {cv::IMWRITE_PNG_COMPRESSION, 9})) throw FileError(directory.string() + "/report.png: cannot encode the PNG");
  writes.stage(directory / "report.png", std::string(png.begin(), png.end()));
  writes.stage(directory / "report.txt", summary);
}

}  // namespace pantilt::report
