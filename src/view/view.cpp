// Click to aim (view.hpp): the window's loop, the overlays, and a click turned into a world point.
#include "pantilt/view/view.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/core/aim.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::view {
namespace {

/// The median of the valid depth readings (m) in a 5 x 5 window at the pixel; empty: none.
std::optional<double> depth_at(const cv::Mat& depth, double scale_m, const Eigen::Vector2d& pixel) {
  std::vector<double> z;
  const int u = int(std::lround(pixel.x())), v = int(std::lround(pixel.y()));
  for (int r = v - 2; r <= v + 2; ++r) {
    for (int c = u - 2; c <= u + 2; ++c) {
      if (r >= 0 && c >= 0 && r < depth.rows && c < depth.cols && depth.at<std::uint16_t>(r, c) > 0) {
        z.push_back(depth.at<std::uint16_t>(r, c) * scale_m);
      }
    }
  }
  if (z.empty()) return std::nullopt;
  std::nth_element(z.begin(), z.begin() + long(z.size() / 2), z.end());
  return z[z.size() / 2];
}

/// Where the ray through a pixel meets the plane of the board's corners (camera frame).
std::optional<Eigen::Vector3d> on_board_plane(const std::vector<Eigen::Vector3d>& corners, const Eigen::Vector3d& ray) {
  if (corners.size() < 3) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : corners) centroid += p;
  centroid /= double(corners.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : corners) scatter += (p - centroid) * (p - centroid).transpose();
  const Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvectors().col(0);
  const double along = normal.dot(ray);
  if (std::abs(along) < 1e-9) return std::nullopt;
  const double s = normal.dot(centroid) / along;
  if (!(s > 0.0)) return std::nullopt;
  return Eigen::Vector3d(s * ray);
}

struct Click {
  bool pending = false;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
};

void on_mouse(int event, int x, int y, int /*flags*/, void* data) {
  if (event != cv::EVENT_LBUTTONDOWN) return;
  auto* click = static_cast<Click*>(data);
  click->pending = true;
  click->pixel = Eigen::Vector2d(x, y);
}

/// The frame with its overlays: the board's corners, the axes' traces, the chosen pixel, a status line.
cv::Mat overlaid(const cv::Mat& color, const vision::ImageCorners& found, const PanTiltModel& model, const JointAngles& at,
                 const Eigen::Vector2d& pixel, const std::string& status, bool overlay) {
  cv::Mat canvas = color.clone();
  if (overlay) {
    if (found.found()) {
      for (const Eigen::Vector2d& p : found.detection.pixels) cv::circle(canvas, cv::Point2d(p.x(), p.y()), 3, {0, 200, 0}, 1, cv::LINE_AA);
    }
    // Each axis as a line 0.5 m either side of its point, where it lies in front of the camera.
    const std::pair<const RotationAxis*, cv::Scalar> axes[] = {{&model.pan_axis, {255, 128, 0}}, {&model.tilt_axis, {0, 160, 255}}};
    for (const auto& [axis, colour] : axes) {
      std::vector<cv::Point> trace;
      for (double t = -0.5; t <= 0.5; t += 0.02) {
        const Eigen::Vector3d p = model.camera_from_world(axis->point() + t * axis->direction(), at.pan_rad, at.tilt_rad);
        if (p.z() > 0.05) {
          const Eigen::Vector2d uv = model.camera.project(p);
          trace.emplace_back(int(std::lround(uv.x())), int(std::lround(uv.y())));
        }
      }
      if (trace.size() > 1) cv::polylines(canvas, trace, false, colour, 1, cv::LINE_AA);
    }
  }
  const cv::Point centre(int(std::lround(pixel.x())), int(std::lround(pixel.y())));
  cv::drawMarker(canvas, centre, {0, 0, 255}, cv::MARKER_CROSS, 24, 1, cv::LINE_AA);
  cv::putText(canvas, status, {10, canvas.rows - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {255, 255, 255}, 2, cv::LINE_AA);
  cv::putText(canvas, status, {10, canvas.rows - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {0, 0, 0}, 1, cv::LINE_AA);
  return canvas;
}

/// The window: closed when the loop leaves, by any path.
struct Window {
  explicit Window(std::string title) : name(std::move(title)) {
    // The image at the window's origin, one pixel a pixel (no toolbar), so a click's position is the image's.
    cv::namedWindow(name, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
  }
  ~Window() {
    cv::destroyWindow(name);
    cv::waitKey(1);  // highgui closes a window in its event loop
  }
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;
  std::string name;
};

}  // namespace

ViewResult run_view(device::ServoLink& link, capture::Camera& camera, const PanTiltModel& calibrated,
                    const io::DatasetRig& given_rig, const ViewOptions& options) {
  if (!(options.jog_us > 0.0)) throw InputError("view: the jog step must be positive");
  if (!(options.settle_s >= 0.0)) throw InputError("view: the settle time must be at least 0 s");
  if (!(options.range_m >= 0.0)) throw InputError("view: the range must be at least 0 m (0: off)");
  const PanTiltModel model = device::within_board_limits(calibrated, link.limits());
  io::DatasetRig rig = given_rig;
  rig.camera = model.camera;  // the 3D (depth's rays, the board's pose) as the calibration sees it
  const Eigen::Vector2d pixel = options.pixel.value_or(model.camera.principal_point());
  const auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  const auto warn = [&](const std::string& line) {
    if (options.warn) options.warn(line);
  };
  const auto move_to = [&](double pan_us, double tilt_us) {
    capture::move_and_settle(link, camera, model, pan_us, tilt_us, options.settle_s, options.move_timeout_s);
    return link.status();
  };
  move_to(model.pan_servo.rest_us(), model.tilt_servo.rest_us());

  const Window window(options.window);
  Click click;
  cv::setMouseCallback(window.name, on_mouse, &click);
  bool overlay = true;
  ViewResult result;
  std::string status = "click: aim there; arrows: jog; o: overlay; s: save; q: quit";
  char line[240];
  for (; options.frames <= 0 || result.frames < options.frames; ++result.frames) {
    if (options.cancelled && options.cancelled()) break;
    const capture::CapturedFrame captured = camera.grab();
    const vision::ImageCorners found = vision::image_corners(captured.color, captured.depth, rig);
    const device::ServoStatus now = link.status();
    const JointAngles at = model.angles_from_below(now.target_pan_us, now.target_tilt_us);
    cv::imshow(window.name, overlaid(captured.color, found, model, at, pixel, status, overlay));
    const int key = cv::waitKeyEx(30);
    if (result.frames == 0) {
      log("showing " + std::to_string(captured.color.cols) + " x " + std::to_string(captured.color.rows) + " frames");
    }
    if (click.pending) {
      click.pending = false;
      std::snprintf(line, sizeof line, "click at %g,%g", click.pixel.x(), click.pixel.y());
      log(line);
      const Eigen::Vector3d ray = model.camera.ray(click.pixel);
      std::optional<Eigen::Vector3d> point;
      std::optional<std::size_t> corner;  // the board corner clicked, for `correct`
      if (found.found()) {
        for (std::size_t i = 0; i < found.detection.pixels.size(); ++i) {
          if ((found.detection.pixels[i] - click.pixel).norm() < 6.0 && found.points[i]) corner = i;
        }
      }
      if (corner) {
        point = *found.points[*corner];
      } else if (!captured.depth.empty()) {
        if (const std::optional<double> z = depth_at(captured.depth, rig.depth_scale_m, click.pixel)) {
          point = model.camera.unproject(click.pixel, *z);
        }
      } else if (found.found()) {
        std::vector<Eigen::Vector3d> corners;
        for (const auto& p : found.points) {
          if (p) corners.push_back(*p);
        }
        point = on_board_plane(corners, ray);
      }
      if (!point && options.range_m > 0.0) point = options.range_m * ray;
      if (!point) {
        status = "no depth there and no board in view: give a range";
        warn(status);
        continue;
      }
      const Eigen::Vector3d target = model.world_from_camera(*point, at.pan_rad, at.tilt_rad);
      AimOptions aim_options;
      aim_options.pixel = pixel;
      aim_options.from = at;
      if (options.correct && corner) {
        // The clicked corner is found again in each look: the detected corner nearest where the
        // model predicts it at the look's pulses.
        const capture::TargetFinder find = [&](const capture::CapturedFrame& f, double pan_us, double tilt_us) {
          const vision::ImageCorners again = vision::image_corners(f.color, f.depth, rig);
          if (!again.found()) return std::optional<Eigen::Vector2d>();
          const JointAngles a = model.angles_from_below(pan_us, tilt_us);
          const Eigen::Vector2d predicted = model.camera.project(model.camera_from_world(target, a.pan_rad, a.tilt_rad));
          std::optional<Eigen::Vector2d> best;
          for (const Eigen::Vector2d& p : again.detection.pixels) {
            if (!best || (p - predicted).norm() < (*best - predicted).norm()) best = p;
          }
          return best;
        };
        capture::ClosedLoopOptions loop;
        loop.settle_s = options.settle_s;
        loop.move_timeout_s = options.move_timeout_s;
        const capture::ClosedLoopAim aimed = capture::aim_closed_loop(link, camera, model, target, find, aim_options, loop);
        if (aimed.looks.empty()) {
          status = "cannot aim there (" + std::string(to_string(aimed.open_loop.status)) + ")";
          warn(status + ": " + aimed.open_loop.message);
          continue;
        }
        std::snprintf(line, sizeof line, "aimed at %.3f,%.3f,%.3f m: pan %.1f us, tilt %.1f us, closed loop: %zu looks, %s",
                      target.x(), target.y(), target.z(), aimed.looks.back().pan_us, aimed.looks.back().tilt_us,
                      aimed.looks.size(), aimed.stopped.c_str());
      } else {
        const AimResult aimed = aim(model, target, aim_options);
        if (aimed.status != AimStatus::ok) {
          status = "cannot aim there (" + std::string(to_string(aimed.status)) + ")";
          warn(status + ": " + aimed.message);
          continue;
        }
        const device::ServoStatus moved = move_to(aimed.pan_us, aimed.tilt_us);
        std::snprintf(line, sizeof line, "aimed at %.3f,%.3f,%.3f m: pan %.1f us, tilt %.1f us", target.x(), target.y(),
                      target.z(), moved.target_pan_us, moved.target_tilt_us);
      }
      ++result.aims;
      status = line;
      log(line);
      continue;
    }
    if (key < 0) continue;
    const int k = key & 0xFFFF;
    double pan_us = now.target_pan_us, tilt_us = now.target_tilt_us;
    // Arrow keys (GTK's key codes) and h/j/k/l: right and up turn the camera right and up.
    if (k == 0xFF51 || k == 'h') pan_us -= options.jog_us;
    if (k == 0xFF53 || k == 'l') pan_us += options.jog_us;
    if (k == 0xFF52 || k == 'k') tilt_us += options.jog_us;
    if (k == 0xFF54 || k == 'j') tilt_us -= options.jog_us;
    if (pan_us != now.target_pan_us || tilt_us != now.target_tilt_us) {
      const device::ServoStatus moved = move_to(std::clamp(pan_us, model.pan_servo.min_us(), model.pan_servo.max_us()),
                                                std::clamp(tilt_us, model.tilt_servo.min_us(), model.tilt_servo.max_us()));
      std::snprintf(line, sizeof line, "jogged to pan %.1f us, tilt %.1f us", moved.target_pan_us, moved.target_tilt_us);
      status = line;
      log(line);
    } else if (k == 'o') {
      overlay = !overlay;
    } else if (k == 's') {
      std::snprintf(line, sizeof line, "view_%03zu.png", result.saved.size());
      const std::filesystem::path path = options.save_dir / line;
      std::vector<uchar> png;
      cv::imencode(".png", captured.color, png);
      io::write_file_atomically(path, std::string(png.begin(), png.end()));
      result.saved.push_back(path);
      log("saved " + path.string());
    } else if (k == 'q' || k == 27) {
      ++result.frames;
      break;
    }
  }
  return result;
}

}  // namespace pantilt::view
