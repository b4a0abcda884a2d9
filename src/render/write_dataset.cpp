// Writes the synthetic rig's sweep as a dataset directory, with truth.yaml, rendering the
// frames in parallel. Everything goes into a temporary directory that is renamed into place.
#include "pantilt/render/dataset_writer.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/core/error.hpp"
#include "pantilt/core/parallel_for.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/render/measured_corners.hpp"
#include "pantilt/render/render.hpp"
#include "pantilt/render/truth.hpp"

namespace pantilt::render {

// The synthetic rig this module renders and writes.
using namespace pantilt::sim;

namespace {

void write_text(const std::filesystem::path& path, const std::string& text) { io::write_file_atomically(path, text); }

void write_png(const std::filesystem::path& path, const cv::Mat& image) {
  if (!cv::imwrite(path.string(), image, {cv::IMWRITE_PNG_COMPRESSION, 1})) {
    throw FileError(path.string() + ": cannot write the PNG");
  }
}

}  // namespace

io::DatasetRig dataset_rig(const Scenario& s) {
  io::DatasetRig rig;
  static_cast<NominalRig&>(rig) = nominal_rig(s);
  // rig.yaml holds each servo's rest pulse and gain; its maps span the hobby range.
  for (ServoMap* map : {&rig.pan_servo, &rig.tilt_servo}) {
    *map = ServoMap(map->rest_us(), map->gain_rad_per_us(), kHobbyMin_us, kHobbyMax_us);
  }
  rig.depth_scale_m = s.sensor.depth_scale_m;
  return rig;
}

namespace {

/// Removes DIR.partial-PID directories beside `directory` whose process is gone (a writer
/// killed mid-write leaves its directory behind); another running writer's is left alone.
void remove_stale_partials(const std::filesystem::path& directory) {
  namespace fs = std::filesystem;
  const std::string prefix = directory.filename().string() + ".partial-";
  const fs::path parent = directory.has_parent_path() ? directory.parent_path() : fs::path(".");
  std::error_code error;
  for (fs::directory_iterator it(parent, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.rfind(prefix, 0) != 0 || name.size() == prefix.size() ||
        name.find_first_not_of("0123456789", prefix.size()) != std::string::npos) {
      continue;
    }
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    if (pid <= 0 || pid == ::getpid() || ::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code ignored;
    if (fs::is_directory(fs::symlink_status(it->path(), ignored))) fs::remove_all(it->path(), ignored);
  }
}

}  // namespace

void write_dataset(const Scenario& s, const std::filesystem::path& directory, const DatasetWriteOptions& options) {
  namespace fs = std::filesystem;
  if (fs::exists(directory) && !(fs::is_directory(directory) && fs::is_empty(directory))) {
    throw FileError(directory.string() + ": exists and is not an empty directory; choose a new --out");
  }
  const fs::path parent = directory.has_parent_path() ? directory.parent_path() : fs::path(".");
  if (!fs::is_directory(parent)) throw FileError(parent.string() + ": no such directory");
  const bool writes_corners = options.intrinsics || s.sensor.has_depth;
  if (!writes_corners && !options.images) {
    throw InputError("a dataset without intrinsics and without depth needs its images: its corners' 3D positions "
                     "(PnP) need the camera");
  }
  const fs::path temporary = directory.string() + ".partial-" + std::to_string(::getpid());
  remove_stale_partials(directory);
  fs::remove_all(temporary);
  try {
    fs::create_directories(temporary);
    const std::vector<FrameObservation> frames = observe_sweep(s);

    io::DatasetRig rig = dataset_rig(s);
    rig.intrinsics_given = options.intrinsics;
    std::vector<io::DatasetFrame> rows;
    std::vector<io::DatasetCorner> corners;
    for (const FrameObservation& f : frames) {
      rows.push_back({f.frame, f.pan_us, f.tilt_us, options.images ? io::frame_image_name("color", f.frame) : "",
                      options.images && s.sensor.has_depth ? io::frame_image_name("depth", f.frame) : "", f.station});
      if (!writes_corners) continue;
      const vision::Corners3d measured = measured_corners(s, f);
      for (std::size_t i = 0; i < f.corners.size(); ++i) {
        corners.push_back({f.frame, f.corners[i].row, f.corners[i].col, measured.camera_m[i]});
      }
    }
    write_text(temporary / "rig.yaml", io::format_rig(rig));
    write_text(temporary / "frames.csv", io::format_frames(rows));
    if (writes_corners) write_text(temporary / "corners.csv", io::format_corners(corners));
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

}  // namespace pantilt::render
