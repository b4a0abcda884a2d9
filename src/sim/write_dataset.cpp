// Writes the synthetic rig's sweep as a dataset directory, with truth.yaml, rendering the
// frames in parallel. Everything goes into a temporary directory that is renamed into place.
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>

#include "pantilt/core/error.hpp"
#include "pantilt/core/parallel_for.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/io/number_format.hpp"
#include "pantilt/sim/render.hpp"

namespace pantilt::sim {
namespace {


std::string truth_section(const Scenario& s, const std::vector<FrameObservation>& frames) {
  YAML::Emitter out;
  out << YAML::Comment("The synthetic rig's truth, beyond the calibration above: how its servos really move, "
                       "where the board is, and where each frame's servos settled.");
  out << YAML::BeginMap << YAML::Key << "truth" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "preset" << YAML::Value << s.name;
  out << YAML::Key << "seed" << YAML::Value << s.seed;
  const auto behaviour = [&](const char* name, const ServoBehaviour& b, const ServoMap& nominal) {
    out << YAML::Key << name << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "nominal_gain_rad_per_us" << YAML::Value << io::shortest_decimal(nominal.gain_rad_per_us());
    out << YAML::Key << "backlash_us" << YAML::Value << io::shortest_decimal(b.backlash_us);
    out << YAML::Key << "deadband_us" << YAML::Value << io::shortest_decimal(b.deadband_us);
    out << YAML::Key << "jitter_us" << YAML::Value << io::shortest_decimal(b.jitter_us);
    out << YAML::EndMap;
  };
  behaviour("pan_servo", s.pan_behaviour, s.pan_nominal);
  behaviour("tilt_servo", s.tilt_behaviour, s.tilt_nominal);
  // What the fast observation level of a later run on this rig (pt_eval --dataset) needs.
  out << YAML::Key << "sensor" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "has_depth" << YAML::Value << s.sensor.has_depth;
  out << YAML::Key << "pixel_sigma_px" << YAML::Value << io::shortest_decimal(s.sensor.pixel_sigma_px);
  out << YAML::Key << "depth_noise" << YAML::Value << s.sensor.depth_noise;
  out << YAML::Key << "integer_depth_lookup" << YAML::Value << s.sensor.integer_depth_lookup;
  out << YAML::EndMap;
  out << YAML::Key << "world_T_board" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "rotation" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out << io::shortest_decimal(s.world_T_board.linear()(r, c));
  }
  out << YAML::EndSeq;
  out << YAML::Key << "translation_m" << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int r = 0; r < 3; ++r) out << io::shortest_decimal(s.world_T_board.translation()[r]);
  out << YAML::EndSeq << YAML::EndMap;
  out << YAML::Key << "frames" << YAML::Value << YAML::BeginSeq;
  for (const FrameObservation& f : frames) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "frame" << YAML::Value << f.frame << YAML::Key << "pan_rad"
        << YAML::Value << io::shortest_decimal(f.true_angles.pan_rad) << YAML::Key << "tilt_rad" << YAML::Value
        << io::shortest_decimal(f.true_angles.tilt_rad) << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

void write_text(const std::filesystem::path& path, const std::string& text) { io::write_file_atomically(path, text); }

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw FileError(path.string() + ": cannot write the PNG");
  }
}

}  // namespace

std::vector<Eigen::Vector3d> measured_corners(const Scenario& s, const FrameObservation& frame) {
  std::vector<Eigen::Vector3d> corners;
  if (s.sensor.has_depth) {
    for (const CornerObservation& c : frame.corners) corners.push_back(c.camera_m);
    return corners;
  }
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> image;
  for (const CornerObservation& c : frame.corners) {
    const Eigen::Vector3d p = s.board.corner_m(c.row, c.col);
    object.emplace_back(p.x(), p.y(), p.z());
    image.emplace_back(c.pixel.x(), c.pixel.y());
  }
  const PinholeCamera& camera = s.truth.camera;
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::vector<double> distortion(camera.distortion.begin(), camera.distortion.end());
  cv::Vec3d rvec;
  cv::Vec3d tvec;
  if (!cv::solvePnP(object, image, k, distortion, rvec, tvec, false, cv::SOLVEPNP_ITERATIVE)) {
    throw Error("PnP failed for frame " + std::to_string(frame.frame));
  }
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  for (const cv::Point3d& p : object) {
    const cv::Vec3d q = r * cv::Vec3d(p.x, p.y, p.z) + tvec;
    corners.emplace_back(q[0], q[1], q[2]);
  }
  return corners;
}

std::string format_truth(const Scenario& s, const std::vector<FrameObservation>& frames) {
  return io::format_calibration({true_calibration(s)}) + truth_section(s, frames);
}

io::DatasetRig dataset_rig(const Scenario& s) {
  // rig.yaml holds each servo's rest pulse and gain; its maps span the hobby range.
  const auto as_in_rig_yaml = [](const ServoMap& nominal) {
    return ServoMap(nominal.rest_us(), nominal.gain_rad_per_us(), kHobbyMin_us, kHobbyMax_us);
  };
  io::DatasetRig rig;
  rig.camera = s.truth.camera;
  rig.board = s.board;
  rig.pan_servo = as_in_rig_yaml(s.pan_nominal);
  rig.tilt_servo = as_in_rig_yaml(s.tilt_nominal);
  rig.depth_scale_m = s.sensor.depth_scale_m;
  return rig;
}

void write_dataset(const Scenario& s, const std::filesystem::path& directory, const DatasetWriteOptions& options) {
  namespace fs = std::filesystem;
  if (fs::exists(directory) && !(fs::is_directory(directory) && fs::is_empty(directory))) {
    throw FileError(directory.string() + ": exists and is not an empty directory; choose a new --out");
  }
  const fs::path parent = directory.has_parent_path() ? directory.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw FileError(parent.string() + ": no such directory");
  const fs::path temporary = directory.string() + ".partial-" + std::to_string(::getpid());
  fs::remove_all(temporary);
  try {
    fs::create_directories(temporary);
    const std::vector<FrameObservation> frames = observe_sweep(s);

    const io::DatasetRig rig = dataset_rig(s);
    std::vector<io::DatasetFrame> rows;
    std::vector<io::DatasetCorner> corners;
    for (const FrameObservation& f : frames) {
      rows.push_back({f.frame, f.pan_us, f.tilt_us, options.images ? io::frame_image_name("color", f.frame) : "",
                      options.images && s.sensor.has_depth ? io::frame_image_name("depth", f.frame) : ""});
      const std::vector<Eigen::Vector3d> measured = measured_corners(s, f);
      for (std::size_t i = 0; i < f.corners.size(); ++i) {
        corners.push_back({f.frame, f.corners[i].row, f.corners[i].col, measured[i]});
      }
    }
    write_text(temporary / "rig.yaml", io::format_rig(rig));
    write_text(temporary / "frames.csv", io::format_frames(rows));
    write_text(temporary / "corners.csv", io::format_corners(corners));
    write_text(temporary / "truth.yaml", format_truth(s, frames));

    if (options.images) {
      fs::create_directory(temporary / "color");
      if (s.sensor.has_depth) fs::create_directory(temporary / "depth");
      const RayMap rays(s.truth.camera);
      parallel_for(
          frames.size(), options.threads,
          [&](std::size_t k) {
            const RenderedFrame image = render_frame(s, frames[k], rays);
            write_png(temporary / io::frame_image_name("color", frames[k].frame), image.color);
            if (!image.depth.empty()) write_png(temporary / io::frame_image_name("depth", frames[k].frame), image.depth);
          },
          options.progress);
    }
    if (fs::exists(directory)) fs::remove(directory);  // the empty directory it replaces
    fs::rename(temporary, directory);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(temporary, ignored);
    throw;
  }
}

}  // namespace pantilt::sim
