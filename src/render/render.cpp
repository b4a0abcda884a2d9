// Ray-traced images of the synthetic rig: each pixel's ray meets the board plane or the
// background plane; pixels near an edge (a square's side, the board's outline) are
// supersampled (32 samples), the rest take one sample at their centre. Then blur and noise (colour),
// and the time-of-flight sensor's imperfections (depth).
#include "pantilt/render/render.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "pantilt/sim/random.hpp"

namespace pantilt::render {

// The synthetic rig this module renders and writes.
using namespace pantilt::sim;

namespace {

constexpr double kWhite = 235.0;
constexpr double kBlack = 20.0;
/// Samples per edge pixel, on a rank-1 lattice: sample i at ((i + 1/2) / n, ((7 i mod n) + 1/2) / n)
/// of the pixel. Every sample has its own x and its own y, so an edge along either image axis
/// is resolved to 1/n px (a 4 x 4 grid would resolve it to 1/4 px and bias the corners).
constexpr int kSamples = 64;
constexpr int kLatticeStep = 23;  // coprime with kSamples
constexpr int kDepthSamples = 16;
constexpr int kDepthLatticeStep = 5;  // coprime with kDepthSamples

enum RenderStream : std::uint64_t { kColourNoise = 11, kDepthNoise = 12, kHoles = 13, kDropout = 14, kLateral = 15 };

/// What one ray sees.
struct Hit {
  bool valid = false;  ///< it met the board or the background in front of the camera
  bool board = false;
  double z = 0.0;          ///< depth along the optical axis, metres
  double intensity = 0.0;  ///< grey level
  int square = -1;         ///< index of the dark square it met, or -1
};

/// The frame's geometry in the camera frame: the board and background planes.
class Scene {
 public:
  Scene(const Scenario& s, const FrameObservation& frame) : board_(s.board) {
    const Eigen::Isometry3d camera_T_world =
        s.truth.world_T_camera(frame.true_angles.pan_rad, frame.true_angles.tilt_rad).inverse();
    const Eigen::Isometry3d camera_T_board = camera_T_world * frame.world_T_board;
    board_T_camera_ = camera_T_board.inverse();
    board_normal_ = camera_T_board.linear().col(2);
    board_offset_ = board_normal_.dot(camera_T_board.translation());
    world_T_camera_ = camera_T_world.inverse();
    background_normal_ = camera_T_world.linear().col(2);
    background_offset_ = background_normal_.dot(camera_T_world * Eigen::Vector3d(0, 0, s.background_z_m));
    const double sq = board_.square_m;
    const double margin = s.board_margin_squares * sq;
    extent_min_ = Eigen::Vector2d(-sq - margin, -sq - margin);
    extent_max_ = Eigen::Vector2d(board_.cols * sq + margin, board_.rows * sq + margin);
  }

  /// The board-plane coordinates where the ray meets it, and the ray parameter (<= 0: behind).
  double board_plane(const Eigen::Vector3d& ray, Eigen::Vector2d& q) const {
    const double t = board_offset_ / board_normal_.dot(ray);
    q = (board_T_camera_ * (t * ray)).head<2>();
    return t;
  }

  bool inside_board(const Eigen::Vector2d& q) const {
    return q.x() >= extent_min_.x() && q.x() <= extent_max_.x() && q.y() >= extent_min_.y() && q.y() <= extent_max_.y();
  }

  Hit sample(const Eigen::Vector3d& ray) const {
    Hit hit;
    Eigen::Vector2d q;
    const double t = board_plane(ray, q);
    if (t > 0.0 && inside_board(q)) {
      hit.valid = hit.board = true;
      hit.z = t * ray.z();
      const double sq = board_.square_m;
      const int ix = int(std::floor(q.x() / sq));
      const int iy = int(std::floor(q.y() / sq));
      const bool in_squares = ix >= -1 && ix < board_.cols && iy >= -1 && iy < board_.rows;
      const bool dark = in_squares && ((ix + iy) % 2 == 0);  // square (-1, -1) is dark
      hit.intensity = dark ? kBlack : kWhite;
      if (dark) hit.square = (iy + 1) * (board_.cols + 1) + (ix + 1);
      return hit;
    }
    const double t_background = background_offset_ / background_normal_.dot(ray);
    if (t_background > 0.0) {
      hit.valid = true;
      hit.z = t_background * ray.z();
      const Eigen::Vector3d p = world_T_camera_ * (t_background * ray);
      // A grey wall with a gentle gradient: no edge of its own to compete with the board's.
      hit.intensity = std::clamp(125.0 + 12.0 * p.x() - 8.0 * p.y(), 60.0, 190.0);
    }
    return hit;
  }

  /// Whether the pixel whose centre ray is `ray` lies within ~1.5 pixels of an edge, given the
  /// board-plane footprint of one pixel there.
  bool near_edge(const Eigen::Vector3d& ray, double fx) const {
    Eigen::Vector2d q;
    const double t = board_plane(ray, q);
    if (t <= 0.0) return false;
    const double footprint = 1.5 * t / fx / std::max(std::abs(board_normal_.dot(ray)), 0.05);
    const auto near_interval_edge = [&](double value, double low, double high) {
      return std::abs(value - low) < footprint || std::abs(value - high) < footprint;
    };
    const bool within_outline = q.x() > extent_min_.x() - footprint && q.x() < extent_max_.x() + footprint &&
                                q.y() > extent_min_.y() - footprint && q.y() < extent_max_.y() + footprint;
    if (!within_outline) return false;
    if (near_interval_edge(q.x(), extent_min_.x(), extent_max_.x()) ||
        near_interval_edge(q.y(), extent_min_.y(), extent_max_.y())) {
      return true;
    }
    const double sq = board_.square_m;
    const bool in_squares_x = q.x() > -sq - footprint && q.x() < board_.cols * sq + footprint;
    const bool in_squares_y = q.y() > -sq - footprint && q.y() < board_.rows * sq + footprint;
    const double to_line_x = std::abs(q.x() - sq * std::round(q.x() / sq));
    const double to_line_y = std::abs(q.y() - sq * std::round(q.y() / sq));
    return in_squares_x && in_squares_y && (to_line_x < footprint || to_line_y < footprint);
  }

 private:
  Checkerboard board_;
  Eigen::Isometry3d board_T_camera_;
  Eigen::Isometry3d world_T_camera_;
  Eigen::Vector3d board_normal_;
  double board_offset_ = 0.0;
  Eigen::Vector3d background_normal_;
  double background_offset_ = 0.0;
  Eigen::Vector2d extent_min_;
  Eigen::Vector2d extent_max_;
};

}  // namespace

RayMap::RayMap(const PinholeCamera& camera) : width_(camera.width), height_(camera.height) {
  rays_.resize(std::size_t(width_) * std::size_t(height_));
  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) {
      rays_[std::size_t(v) * std::size_t(width_) + std::size_t(u)] = camera.ray(Eigen::Vector2d(u, v)).cast<float>();
    }
  }
}

Eigen::Vector3d RayMap::ray(double u, double v) const {
  u = std::clamp(u, 0.0, double(width_ - 1));
  v = std::clamp(v, 0.0, double(height_ - 1));
  const int u0 = std::min(int(u), width_ - 2);
  const int v0 = std::min(int(v), height_ - 2);
  const double a = u - u0;
  const double b = v - v0;
  const Eigen::Vector3d r = (1 - a) * (1 - b) * at(u0, v0).cast<double>() + a * (1 - b) * at(u0 + 1, v0).cast<double>() +
                            (1 - a) * b * at(u0, v0 + 1).cast<double>() + a * b * at(u0 + 1, v0 + 1).cast<double>();
  return r.normalized();
}

RenderedFrame render_frame(const Scenario& s, const FrameObservation& frame, const RayMap& rays) {
  const PinholeCamera& camera = s.truth.camera;
  const SensorModel& sensor = s.sensor;
  const Scene scene(s, frame);
  const int width = camera.width;
  const int height = camera.height;
  cv::Mat intensity(height, width, CV_32F);
  cv::Mat depth_m(height, width, CV_32F, cv::Scalar(0));
  // Which dark square each pixel sees, kept only when dark squares drop their depth.
  const bool track_squares = sensor.has_depth && sensor.dark_square_dropout > 0.0;
  cv::Mat dark_square = track_squares ? cv::Mat(height, width, CV_32S, cv::Scalar(-1)) : cv::Mat();
  Rng lateral = stream(s.seed, kLateral, std::uint64_t(frame.frame));
  for (int v = 0; v < height; ++v) {
    float* row_intensity = intensity.ptr<float>(v);
    float* row_depth = depth_m.ptr<float>(v);
    int* row_square = track_squares ? dark_square.ptr<int>(v) : nullptr;
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d centre_ray = rays.at(u, v).cast<double>();
      if (!scene.near_edge(centre_ray, camera.fx)) {
        const Hit hit = scene.sample(centre_ray);
        row_intensity[u] = float(hit.intensity);
        row_depth[u] = hit.valid ? float(hit.z) : 0.0f;
        if (track_squares) row_square[u] = hit.square;
        continue;
      }
      double sum_intensity = 0.0;
      double sum_z = 0.0;
      int valid = 0;
      for (int i = 0; i < kSamples; ++i) {
        const double du = (i + 0.5) / kSamples - 0.5;
        const double dv = ((i * kLatticeStep) % kSamples + 0.5) / kSamples - 0.5;
        const Hit hit = scene.sample(rays.ray(u + du, v + dv));
        sum_intensity += hit.intensity;
        if (hit.valid) {
          sum_z += hit.z;
          ++valid;
        }
      }
      row_intensity[u] = float(sum_intensity / kSamples);
      if (sensor.flying_pixels && sensor.lateral_sigma_px > 0.0) {
        // A time-of-flight pixel that sees two surfaces reports a depth between them, mixed
        // over a footprint that lateral noise shifts (16 samples on a lattice suffice for depth).
        const double shift_u = normal(lateral, sensor.lateral_sigma_px);
        const double shift_v = normal(lateral, sensor.lateral_sigma_px);
        double shifted_z = 0.0;
        int shifted_valid = 0;
        for (int i = 0; i < kDepthSamples; ++i) {
          const double du = (i + 0.5) / kDepthSamples - 0.5 + shift_u;
          const double dv = ((i * kDepthLatticeStep) % kDepthSamples + 0.5) / kDepthSamples - 0.5 + shift_v;
          const Hit hit = scene.sample(rays.ray(u + du, v + dv));
          if (hit.valid) {
            shifted_z += hit.z;
            ++shifted_valid;
          }
        }
        row_depth[u] = shifted_valid > 0 ? float(shifted_z / shifted_valid) : 0.0f;
      } else if (sensor.flying_pixels) {
        row_depth[u] = valid > 0 ? float(sum_z / valid) : 0.0f;
      } else {
        // One surface, from where the pixel really samples (lateral noise).
        const Hit hit = scene.sample(rays.ray(u + normal(lateral, sensor.lateral_sigma_px),
                                              v + normal(lateral, sensor.lateral_sigma_px)));
        row_depth[u] = hit.valid ? float(hit.z) : 0.0f;
      }
      if (track_squares) row_square[u] = scene.sample(centre_ray).square;
    }
  }

  RenderedFrame rendered;
  if (sensor.blur_sigma_px > 0.0) cv::GaussianBlur(intensity, intensity, cv::Size(0, 0), sensor.blur_sigma_px);
  if (sensor.image_noise_sigma > 0.0) {
    cv::RNG rng(std::uint64_t(stream(s.seed, kColourNoise, std::uint64_t(frame.frame))()));
    cv::Mat noise(height, width, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, sensor.image_noise_sigma);
    intensity += noise;
  }
  cv::Mat grey;
  intensity.convertTo(grey, CV_8U);  // rounds and saturates
  cv::cvtColor(grey, rendered.color, cv::COLOR_GRAY2BGR);

  if (!sensor.has_depth) return rendered;
  if (sensor.depth_noise) {
    cv::RNG rng(std::uint64_t(stream(s.seed, kDepthNoise, std::uint64_t(frame.frame))()));
    cv::Mat noise(height, width, CV_32F);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 1.0);
    for (int v = 0; v < height; ++v) {
      float* row = depth_m.ptr<float>(v);
      const float* n = noise.ptr<float>(v);
      for (int u = 0; u < width; ++u) {
        if (row[u] > 0.0f) row[u] += float(depth_sigma_m(sensor.depth_noise_law, row[u]) * n[u]);
      }
    }
  }
  rendered.depth = cv::Mat(height, width, CV_16U);
  for (int v = 0; v < height; ++v) {
    const float* z = depth_m.ptr<float>(v);
    std::uint16_t* out = rendered.depth.ptr<std::uint16_t>(v);
    for (int u = 0; u < width; ++u) {
      const double units = std::round(z[u] / sensor.depth_scale_m);
      out[u] = (z[u] > 0.0f && units < 65535.0) ? std::uint16_t(units) : std::uint16_t(0);
    }
  }
  if (track_squares) {
    Rng rng = stream(s.seed, kDropout, std::uint64_t(frame.frame));
    std::vector<bool> dropped(std::size_t((s.board.cols + 1) * (s.board.rows + 1)));
    for (std::size_t i = 0; i < dropped.size(); ++i) dropped[i] = uniform(rng, 0, 1) < sensor.dark_square_dropout;
    for (int v = 0; v < height; ++v) {
      const int* square = dark_square.ptr<int>(v);
      std::uint16_t* out = rendered.depth.ptr<std::uint16_t>(v);
      for (int u = 0; u < width; ++u) {
        if (square[u] >= 0 && dropped[std::size_t(square[u])]) out[u] = 0;
      }
    }
  }
  Rng holes = stream(s.seed, kHoles, std::uint64_t(frame.frame));
  for (int h = 0; h < sensor.holes_per_frame; ++h) {
    const cv::Point centre(int(uniform(holes, 0, width)), int(uniform(holes, 0, height)));
    const cv::Size axes(int(uniform(holes, 3, 15)), int(uniform(holes, 3, 15)));
    cv::ellipse(rendered.depth, centre, axes, uniform(holes, 0, 180), 0, 360, cv::Scalar(0), cv::FILLED);
  }
  return rendered;
}

}  // namespace pantilt::render
