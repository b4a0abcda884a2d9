// dataset_corners(): the rest frame first (no board there ends the search at once), then
// detection and 3D per frame in parallel (each in the detector's own
// order: the 3D of a pixel does not depend on the order, so both are permuted afterwards),
// then the canonical order frame by frame outwards from the rest frame in pulses (each board
// station's frames from that station's first frame, on their own).
#include "pantilt/vision/dataset_corners.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <optional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/core/error.hpp"
#include "pantilt/core/parallel_for.hpp"
#include "pantilt/vision/board_detection.hpp"
#include "pantilt/vision/corner_order.hpp"
#include "pantilt/vision/corners_3d.hpp"

namespace pantilt::vision {

const char* to_string(CornerMode mode) {
  switch (mode) {
    case CornerMode::rgbd: return "rgbd";
    case CornerMode::rgb: return "rgb";
    case CornerMode::automatic: return "auto";
  }
  return "?";
}

CornerMode corner_mode_from_string(const std::string& name) {
  if (name == "rgbd") return CornerMode::rgbd;
  if (name == "rgb") return CornerMode::rgb;
  if (name == "auto") return CornerMode::automatic;
  throw InputError("unknown corner mode '" + name + "': use rgbd, rgb or auto");
}

namespace {

/// One frame in the detector's order: its pixels and each pixel's 3D corner (if any).
struct RawFrame {
  FrameCorners result;
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Matrix2d> pixel_covariances;  ///< per unit image noise; empty: none
  std::vector<std::optional<Eigen::Vector3d>> points;
  std::vector<Eigen::Matrix3d> covariances;
};

cv::Mat read_image(const std::filesystem::path& path, int flags, int expected_type, const io::DatasetRig& rig,
                   const char* what) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": no such " + std::string(what) + " image");
  const cv::Mat image = cv::imread(path.string(), flags);
  if (image.empty()) {
    throw InputError(path.string() + ": cannot be decoded as an image (corrupt, or not a " + std::string(io::kImageFormats) + " file)");
  }
  if (image.cols != rig.camera.width || image.rows != rig.camera.height) {
    throw InputError(path.string() + ": " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                     " pixels; rig.yaml's camera is " + std::to_string(rig.camera.width) + " x " +
                     std::to_string(rig.camera.height));
  }
  if (image.type() != expected_type) {
    throw InputError(path.string() + ": a " + std::string(what) + " image must be " +
                     (expected_type == CV_16UC1 ? "16-bit single-channel" : "8-bit colour or grey"));
  }
  return image;
}

/// A colour image as the sensor took it: an EXIF orientation (a phone held upright) would turn
/// it away from the camera's intrinsics.
cv::Mat read_colour(const std::filesystem::path& path, const io::DatasetRig& rig) {
  return read_image(path, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION, CV_8UC3, rig, "colour");
}

RawFrame process_frame(const io::Dataset& dataset, std::size_t index, CornerMode mode, const CornerOptions& options) {
  const io::DatasetFrame& f = dataset.frames[index];
  const io::DatasetRig& rig = dataset.rig;
  RawFrame raw;
  raw.result.frame = f.frame;
  if (f.color.empty()) throw InputError("frames.csv: frame " + std::to_string(f.frame) + " names no colour image");
  const cv::Mat color = read_colour(dataset.directory / f.color, rig);
  cv::Mat depth;
  if (mode == CornerMode::rgbd) depth = read_image(dataset.directory / f.depth, cv::IMREAD_UNCHANGED, CV_16UC1, rig, "depth");
  ImageCorners found = image_corners(color, depth, rig, options);
  if (!found.found()) {
    raw.result.warning = f.color + ": " + found.failure + "; frame " + std::to_string(f.frame) + " skipped";
    return raw;
  }
  raw.result.detector = found.detection.detector;
  raw.pixels = std::move(found.detection.pixels);
  if (options.corner_covariances && found.detection.covariances.size() == raw.pixels.size()) {
    raw.pixel_covariances = std::move(found.detection.covariances);
    raw.result.image_noise = found.detection.image_noise;
  }
  raw.points = std::move(found.points);
  raw.covariances = std::move(found.covariances);
  return raw;
}

double pulse_distance(const io::DatasetFrame& a, const io::DatasetFrame& b) {
  return std::abs(a.pan_us - b.pan_us) + std::abs(a.tilt_us - b.tilt_us);
}

}  // namespace

ImageCorners image_corners(const cv::Mat& color, const cv::Mat& depth, const io::DatasetRig& rig,
                           const CornerOptions& options) {
  ImageCorners out;
  out.detection = options.detector ? options.detector(color, rig.board.cols, rig.board.rows)
                                   : detect_board(color, rig.board.cols, rig.board.rows);
  if (!out.detection.found) {
    out.failure = out.detection.reason;
    return out;
  }
  const std::vector<Eigen::Vector2d>& pixels = out.detection.pixels;
  if (!depth.empty()) {
    DepthFitOptions fit;
    // A third of the spacing each side: the window stays on the four squares at the corner.
    fit.half_window_px = std::clamp(int(corner_spacing_px(pixels, rig.board.cols, rig.board.rows) / 3), 2, 15);
    for (const Eigen::Vector2d& p : pixels) out.points.push_back(corner_from_depth(depth, rig.depth_scale_m, rig.camera, p, fit));
    return out;
  }
  const std::optional<Corners3d> pnp = corners_from_pnp(pixels, rig.board, rig.camera, options.pixel_sigma_px);
  if (!pnp) {
    out.failure = "the board's pose could not be found (PnP failed)";
    out.detection.found = false;
    return out;
  }
  for (const Eigen::Vector3d& p : pnp->camera_m) out.points.emplace_back(p);
  out.covariances = pnp->covariance_m2;
  return out;
}

DatasetCorners dataset_corners(const io::Dataset& dataset, const CornerOptions& options) {
  const io::DatasetRig& rig = dataset.rig;
  const int cols = rig.board.cols;
  const int rows = rig.board.rows;
  DatasetCorners out;
  const bool every_frame_has_depth = std::all_of(dataset.frames.begin(), dataset.frames.end(),
                                                 [](const io::DatasetFrame& f) { return !f.depth.empty(); });
  out.mode = options.mode == CornerMode::automatic ? (every_frame_has_depth ? CornerMode::rgbd : CornerMode::rgb)
                                                   : options.mode;
  if (out.mode == CornerMode::rgbd && !every_frame_has_depth) {
    throw CornerSetupError("frames.csv: corners from depth (the rgbd mode) need a depth image for every frame",
                           CornerSetupError::Advice::colour_only);
  }
  if (dataset.rest_frame < 0) throw InputError("frames.csv: no rest frame (both servos at their rest pulses)");

  // 1. The rest frame first, alone: without the board there (most often a board size in
  // rig.yaml that is not the board's, for which the detector may search a long time per
  // frame) nothing can be calibrated, and the user hears so at once, not after every frame.
  std::vector<RawFrame> raw(dataset.frames.size());
  const std::size_t rest = std::size_t(dataset.rest_frame);
  raw[rest] = process_frame(dataset, rest, out.mode, options);
  const int total = int(raw.size());
  if (options.progress) options.progress(1, total);
  if (raw[rest].pixels.empty()) {
    const cv::Mat color = read_colour(dataset.directory / dataset.frames[rest].color, rig);
    throw InputError(dataset.frames[rest].color + ": the rest frame must show the whole board (" +
                     raw[rest].result.warning + "); " + board_size_advice(color, cols, rows));
  }
  if (out.mode == CornerMode::rgbd &&
      std::none_of(raw[rest].points.begin(), raw[rest].points.end(), [](const auto& p) { return p.has_value(); })) {
    throw CornerSetupError(dataset.frames[rest].depth + ": no depth at any of the board's corners in the rest frame (all "
                           "zero: is the depth stream on and registered to colour?)",
                           CornerSetupError::Advice::colour_only);
  }
  // 2. The other frames, in parallel.
  std::vector<std::size_t> others;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    if (k != rest) others.push_back(k);
  }
  std::function<void(int, int)> progress;
  if (options.progress) progress = [&](int done, int) { options.progress(done + 1, total); };
  parallel_for(others.size(), options.threads,
               [&](std::size_t k) { raw[others[k]] = process_frame(dataset, others[k], out.mode, options); }, progress);

  // 3. The canonical order: the rest frame's, then outwards in pulses, each frame matched to
  // the nearest frame already ordered.
  // Each station's board is followed on its own: from the rest frame (station 0), or the
  // station's first frame with the board, put upright.
  std::vector<std::vector<int>> order(raw.size());
  std::vector<std::vector<Eigen::Vector2d>> ordered_pixels(raw.size());
  std::map<int, std::size_t> root{{0, rest}};
  for (std::size_t k = 0; k < raw.size(); ++k) {
    if (!raw[k].pixels.empty()) root.emplace(dataset.frames[k].station, k);
  }
  for (const auto& [station, first] : root) {
    order[first] = order_rest_frame(raw[first].pixels, cols, rows);
    ordered_pixels[first] = reorder(raw[first].pixels, order[first]);
  }
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < raw.size(); ++k) {
    if (k != root.at(dataset.frames[k].station) && !raw[k].pixels.empty()) pending.push_back(k);
  }
  std::stable_sort(pending.begin(), pending.end(), [&](std::size_t a, std::size_t b) {
    return pulse_distance(dataset.frames[a], dataset.frames[root.at(dataset.frames[a].station)]) <
           pulse_distance(dataset.frames[b], dataset.frames[root.at(dataset.frames[b].station)]);
  });
  std::vector<std::size_t> done_frames;
  for (const auto& [station, first] : root) done_frames.push_back(first);
  for (const std::size_t k : pending) {
    std::size_t reference = root.at(dataset.frames[k].station);
    for (const std::size_t d : done_frames) {
      if (dataset.frames[d].station != dataset.frames[k].station) continue;
      if (pulse_distance(dataset.frames[k], dataset.frames[d]) < pulse_distance(dataset.frames[k], dataset.frames[reference])) {
        reference = d;
      }
    }
    const OrderMatch match = order_like(raw[k].pixels, ordered_pixels[reference], cols, rows);
    if (!match.decided) {
      char numbers[160];
      std::snprintf(numbers, sizeof numbers, "the best grid orientation is %.1f px from it, the next %.1f px", match.best_px,
                    match.second_px);
      throw InputError(dataset.frames[k].color + ": the corner order cannot be decided against frame " +
                       std::to_string(dataset.frames[reference].frame) + " (" + numbers +
                       "); the sweep's steps may be too large for the board to be followed");
    }
    order[k] = match.map;
    ordered_pixels[k] = reorder(raw[k].pixels, order[k]);
    done_frames.push_back(k);
  }

  // 4. The corners in canonical order.
  for (std::size_t k = 0; k < raw.size(); ++k) {
    FrameCorners result = std::move(raw[k].result);
    if (!order[k].empty()) {
      result.used = true;
      result.pixels = ordered_pixels[k];
      const std::vector<std::optional<Eigen::Vector3d>> points = reorder(raw[k].points, order[k]);
      const std::vector<Eigen::Matrix3d> covariances =
          raw[k].covariances.empty() ? std::vector<Eigen::Matrix3d>{} : reorder(raw[k].covariances, order[k]);
      const std::vector<Eigen::Matrix2d> pixel_covariances =
          raw[k].pixel_covariances.empty() ? std::vector<Eigen::Matrix2d>{} : reorder(raw[k].pixel_covariances, order[k]);
      for (int i = 0; i < cols * rows; ++i) {
        if (!points[std::size_t(i)]) {
          ++result.dropped_corners;
          continue;
        }
        result.corners.push_back({result.frame, i / cols, i % cols, *points[std::size_t(i)]});
        result.corner_pixels.push_back(result.pixels[std::size_t(i)]);
        if (!covariances.empty()) result.covariance_m2.push_back(covariances[std::size_t(i)]);
        if (!pixel_covariances.empty()) result.pixel_covariance_px2.push_back(pixel_covariances[std::size_t(i)]);
      }
      ++out.frames_used;
      out.dropped_corners += result.dropped_corners;
    } else {
      out.warnings.push_back(result.warning);
    }
    out.frames.push_back(std::move(result));
  }

  // 5. The pixel covariances scaled so that their mean variance per axis is the detector's
  // noise squared: the detector tells how much better or worse each corner is located, the
  // user's (or the default) sigma how well corners are located on the whole.
  double variance_sum = 0.0;
  double predicted_sum = 0.0;  // each corner's variance per axis by its image's measured noise
  std::size_t count = 0;
  std::size_t predicted = 0;
  for (const FrameCorners& f : out.frames) {
    for (const Eigen::Matrix2d& c : f.pixel_covariance_px2) {
      variance_sum += c.trace() / 2;
      if (!std::isfinite(f.image_noise)) continue;
      predicted_sum += c.trace() / 2 * f.image_noise * f.image_noise;
      ++predicted;
    }
    count += f.pixel_covariance_px2.size();
  }
  if (predicted > 0 && predicted == count) out.image_pixel_sigma_px = std::sqrt(predicted_sum / double(predicted));
  if (count > 0 && variance_sum > 0.0) {
    const double scale = options.pixel_sigma_px * options.pixel_sigma_px / (variance_sum / double(count));
    for (FrameCorners& f : out.frames) {
      for (Eigen::Matrix2d& c : f.pixel_covariance_px2) c *= scale;
    }
  }
  return out;
}

std::vector<io::DatasetCorner> DatasetCorners::all_corners() const {
  std::vector<io::DatasetCorner> corners;
  for (const FrameCorners& f : frames) corners.insert(corners.end(), f.corners.begin(), f.corners.end());
  return corners;
}

IntrinsicsEstimate estimate_intrinsics(const DatasetCorners& found, const Checkerboard& board, int width, int height,
                                       const PinholeCamera* start) {
  std::vector<cv::Point3f> object;
  for (int r = 0; r < board.rows; ++r) {
    for (int c = 0; c < board.cols; ++c) {
      const Eigen::Vector3d x = board.corner_m(r, c);
      object.emplace_back(float(x.x()), float(x.y()), float(x.z()));
    }
  }
  std::vector<std::vector<cv::Point3f>> objects;
  std::vector<std::vector<cv::Point2f>> images;
  for (const FrameCorners& f : found.frames) {
    if (!f.used || f.pixels.size() != object.size()) continue;
    std::vector<cv::Point2f> image;
    for (const Eigen::Vector2d& p : f.pixels) image.emplace_back(float(p.x()), float(p.y()));
    objects.push_back(object);
    images.push_back(image);
  }
  if (images.size() < 3) {
    throw CornerSetupError("the camera's intrinsics cannot be estimated: the whole board was found in " +
                               std::to_string(images.size()) + " frames, and at least 3 are needed",
                           CornerSetupError::Advice::give_intrinsics);
  }
  cv::Mat k;
  cv::Mat distortion;
  int flags = cv::CALIB_FIX_K3;
  if (start != nullptr) {
    k = (cv::Mat_<double>(3, 3) << start->fx, 0, start->cx, 0, start->fy, start->cy, 0, 0, 1);
    distortion = cv::Mat(1, 5, CV_64F);
    for (int i = 0; i < 5; ++i) distortion.at<double>(i) = start->distortion[std::size_t(i)];
    flags |= cv::CALIB_USE_INTRINSIC_GUESS;
  }
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  IntrinsicsEstimate estimate;
  estimate.rms_reprojection_px =
      cv::calibrateCamera(objects, images, cv::Size(width, height), k, distortion, rvecs, tvecs, flags);
  estimate.frames = int(images.size());
  estimate.camera.width = width;
  estimate.camera.height = height;
  estimate.camera.fx = k.at<double>(0, 0);
  estimate.camera.fy = k.at<double>(1, 1);
  estimate.camera.cx = k.at<double>(0, 2);
  estimate.camera.cy = k.at<double>(1, 2);
  for (int i = 0; i < 5; ++i) estimate.camera.distortion[std::size_t(i)] = distortion.at<double>(i);
  return estimate;
}

std::vector<Eigen::Vector2d> DatasetCorners::all_pixels() const {
  std::vector<Eigen::Vector2d> pixels;
  for (const FrameCorners& f : frames) pixels.insert(pixels.end(), f.corner_pixels.begin(), f.corner_pixels.end());
  return pixels;
}

std::vector<Eigen::Matrix3d> DatasetCorners::all_covariances() const {
  std::vector<Eigen::Matrix3d> covariances;
  for (const FrameCorners& f : frames) covariances.insert(covariances.end(), f.covariance_m2.begin(), f.covariance_m2.end());
  return covariances;
}

std::vector<Eigen::Matrix2d> DatasetCorners::all_pixel_covariances() const {
  std::vector<Eigen::Matrix2d> covariances;
  for (const FrameCorners& f : frames) {
    if (f.pixel_covariance_px2.size() != f.corners.size()) return {};
    covariances.insert(covariances.end(), f.pixel_covariance_px2.begin(), f.pixel_covariance_px2.end());
  }
  return covariances;
}

}  // namespace pantilt::vision
