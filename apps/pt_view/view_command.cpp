// pt_view: click to aim. Each frame from the camera is shown with the chosen pixel, the board's
// corners when it is in view, and where the calibrated axes pass; a click turns the clicked
// pixel into a world point (its depth on RGB-D, the board's plane on RGB, or --range along its
// ray) with the pose the board is at, and aims the rig to put it on the chosen pixel, arriving
// from below (closed-loop with --correct when the click is on a board corner).
#include "pt_view/view_command.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/highgui.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <ostream>

#include "common/live_rig.hpp"
#include "common/parse.hpp"
#include "pantilt/capture/closed_loop.hpp"
#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::apps {
namespace {

constexpr const char* kWindow = "pt_view";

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

/// Where the ray through `pixel` meets the plane of the board's corners (camera frame).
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

}  // namespace

int run_view(const ViewCommand& command, std::ostream& out, std::ostream& err) {
  try {
    if (command.calibration.empty() || command.device.empty() || command.camera.empty()) {
      throw InputError("--calib, --device and --camera are needed");
    }
    if (!(command.jog_us > 0.0)) throw InputError("--jog must be positive");
    const io::Calibration calibration = io::read_calibration(command.calibration);
    LiveRigOptions live_options;
    live_options.camera = command.camera;
    live_options.rig = command.rig;
    live_options.device = command.device;
    live_options.sim_widths = command.sim_widths;
    live_options.banner_timeout_s = command.banner_timeout_s;
    LiveRig live = open_camera_and_rig(live_options);
    const std::unique_ptr<device::ServoLink> link = open_board(live_options);
    const PanTiltModel model = device::within_board_limits(calibration.model, link->limits());
    live.rig.camera = model.camera;
    Eigen::Vector2d pixel = model.camera.principal_point();
    if (!command.pixel.empty()) {
      const std::vector<double> uv = parse_numbers(command.pixel, 2, "--pixel");
      pixel = Eigen::Vector2d(uv[0], uv[1]);
    }
    capture::Camera& camera = *live.opened.camera;
    const auto move_to = [&](double pan_us, double tilt_us) {
      const device::ApproachedMove move = device::move_approaching(*link, model, pan_us, tilt_us, 10.0);
      if (move.take_up) camera.passed_through(move.take_up->target_pan_us, move.take_up->target_tilt_us);
      link->wait_s(command.settle_s);
    };
    move_to(model.pan_servo.rest_us(), model.tilt_servo.rest_us());

    // The image at the window's origin, one pixel a pixel (no toolbar), so a click's position is the image's.
    cv::namedWindow(kWindow, cv::WINDOW_AUTOSIZE | cv::WINDOW_GUI_NORMAL);
    Click click;
    cv::setMouseCallback(kWindow, on_mouse, &click);
    bool overlay = true;
    int saved = 0;
    std::string status = "click: aim there; arrows: jog; o: overlay; s: save; q: quit";
    for (int frame = 0; command.frames <= 0 || frame < command.frames; ++frame) {
      const capture::CapturedFrame captured = camera.grab();
      const vision::ImageCorners found = vision::image_corners(captured.color, captured.depth, live.rig);
      const device::ServoStatus now = link->status();
      const JointAngles at = model.angles_from_below(now.target_pan_us, now.target_tilt_us);
      cv::imshow(kWindow, overlaid(captured.color, found, model, at, pixel, status, overlay));
      const int key = cv::waitKeyEx(30);
      if (frame == 0) out << "showing " << captured.color.cols << " x " << captured.color.rows << " frames" << std::endl;
      if (click.pending) {
        click.pending = false;
        out << "click at " << click.pixel.x() << "," << click.pixel.y() << std::endl;
        const Eigen::Vector3d ray = model.camera.ray(click.pixel);
        std::optional<Eigen::Vector3d> point;
        std::optional<int> corner;  // the board corner clicked, for --correct
        if (found.found()) {
          for (std::size_t i = 0; i < found.detection.pixels.size(); ++i) {
            if ((found.detection.pixels[i] - click.pixel).norm() < 6.0 && found.points[i]) corner = int(i);
          }
        }
        if (corner) {
          point = *found.points[std::size_t(*corner)];
        } else if (command.range_m > 0.0) {
          point = command.range_m * ray;
        } else if (!captured.depth.empty()) {
          if (const std::optional<double> z = depth_at(captured.depth, live.rig.depth_scale_m, click.pixel)) {
            point = model.camera.unproject(click.pixel, *z);
          }
        } else if (found.found()) {
          std::vector<Eigen::Vector3d> corners;
          for (const auto& p : found.points) {
            if (p) corners.push_back(*p);
          }
          point = on_board_plane(corners, ray);
        }
        if (!point) {
          status = "no depth there and no board in view: give --range M";
          err << "pt_view: " << status << std::endl;
          continue;
        }
        const Eigen::Vector3d target = model.world_from_camera(*point, at.pan_rad, at.tilt_rad);
        AimOptions aim_options;
        aim_options.pixel = pixel;
        aim_options.from = at;
        char line[240];
        if (command.correct && corner) {
          // The clicked corner is found again in each look: the detected corner nearest where the
          // model predicts it at the look's pulses.
          const capture::TargetFinder find = [&](const capture::CapturedFrame& f, double pan_us, double tilt_us) {
            const vision::ImageCorners again = vision::image_corners(f.color, f.depth, live.rig);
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
          loop.settle_s = command.settle_s;
          const capture::ClosedLoopAim aimed = capture::aim_closed_loop(*link, camera, model, target, find, aim_options, loop);
          std::snprintf(line, sizeof line, "aimed at %.3f,%.3f,%.3f m: pan %.1f us, tilt %.1f us, closed loop: %zu looks, %s",
                        target.x(), target.y(), target.z(), aimed.looks.empty() ? 0.0 : aimed.looks.back().pan_us,
                        aimed.looks.empty() ? 0.0 : aimed.looks.back().tilt_us, aimed.looks.size(), aimed.stopped.c_str());
        } else {
          const AimResult aimed = aim(model, target, aim_options);
          if (aimed.status != AimStatus::ok) {
            status = "cannot aim there (" + std::string(to_string(aimed.status)) + ")";
            err << "pt_view: " << status << ": " << aimed.message << std::endl;
            continue;
          }
          move_to(aimed.pan_us, aimed.tilt_us);
          const device::ServoStatus moved = link->status();
          std::snprintf(line, sizeof line, "aimed at %.3f,%.3f,%.3f m: pan %.1f us, tilt %.1f us", target.x(), target.y(),
                        target.z(), moved.target_pan_us, moved.target_tilt_us);
        }
        status = line;
        out << line << std::endl;
        continue;
      }
      if (key < 0) continue;
      const int k = key & 0xFFFF;
      double pan_us = now.target_pan_us, tilt_us = now.target_tilt_us;
      // Arrow keys (GTK's key codes) and h/j/k/l: right and up turn the camera right and up.
      if (k == 0xFF51 || k == 'h') pan_us -= command.jog_us;
      if (k == 0xFF53 || k == 'l') pan_us += command.jog_us;
      if (k == 0xFF52 || k == 'k') tilt_us += command.jog_us;
      if (k == 0xFF54 || k == 'j') tilt_us -= command.jog_us;
      if (pan_us != now.target_pan_us || tilt_us != now.target_tilt_us) {
        move_to(std::clamp(pan_us, model.pan_servo.min_us(), model.pan_servo.max_us()),
                std::clamp(tilt_us, model.tilt_servo.min_us(), model.tilt_servo.max_us()));
        const device::ServoStatus moved = link->status();
        char line[120];
        std::snprintf(line, sizeof line, "jogged to pan %.1f us, tilt %.1f us", moved.target_pan_us, moved.target_tilt_us);
        status = line;
        out << line << std::endl;
      } else if (k == 'o') {
        overlay = !overlay;
      } else if (k == 's') {
        char name[32];
        std::snprintf(name, sizeof name, "view_%03d.png", saved++);
        const std::filesystem::path path = std::filesystem::path(command.save_dir) / name;
        std::vector<uchar> png;
        cv::imencode(".png", captured.color, png);
        io::write_file_atomically(path, std::string(png.begin(), png.end()));
        out << "saved " << path.string() << std::endl;
      } else if (k == 'q' || k == 27) {
        break;
      }
    }
    cv::destroyAllWindows();
    return kExitOk;
  } catch (const device::DeviceError& e) {
    err << "pt_view: " << e.what() << "\n";
    return kExitDevice;
  } catch (const std::exception& e) {
    err << "pt_view: " << e.what() << "\n";
    return kExitBadInput;
  }
}

}  // namespace pantilt::apps
