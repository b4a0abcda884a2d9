// open_camera(): the camera sources of a live session (see camera.hpp), and the OpenCV
// VideoCapture camera.
#include "pantilt/capture/camera.hpp"

#include <algorithm>
#include <cctype>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/videoio.hpp>

#include "capture/cameras.hpp"
#include "pantilt/core/error.hpp"

namespace pantilt::capture {
namespace {

class VideoCaptureCamera : public Camera {
 public:
  VideoCaptureCamera(const std::string& source, const CameraOptions& options) : source_(source), options_(options) {
    const bool index = !source.empty() && std::all_of(source.begin(), source.end(), [](char c) { return std::isdigit(c); });
    // OpenCV's backends log each failed attempt (GStreamer, V4L2, FFmpeg) before pantilt can
    // say what failed: quiet while opening, the reason told below.
    const cv::utils::logging::LogLevel level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    bool opened = false;
    try {
      opened = index ? capture_.open(std::stoi(source)) : capture_.open(source);
    } catch (...) {
      cv::utils::logging::setLogLevel(level);
      throw;
    }
    cv::utils::logging::setLogLevel(level);
    if (!opened) {
      throw InputError("--camera " + source + ": OpenCV cannot open it as a video device index, file or URL" +
                       (index ? " (is the camera plugged in, and are you in the 'video' group?)" : ""));
    }
    if (options.width > 0 && options.height > 0) {
      capture_.set(cv::CAP_PROP_FRAME_WIDTH, options.width);
      capture_.set(cv::CAP_PROP_FRAME_HEIGHT, options.height);
    }
  }

  CapturedFrame grab() override {
    CapturedFrame frame;
    for (int i = 0; i <= options_.flush_frames; ++i) {
      if (!capture_.read(frame.color) || frame.color.empty()) {
        throw Error("--camera " + source_ + ": no frame came (the camera stopped or the stream ended)");
      }
    }
    if (options_.width > 0 && (frame.color.cols != options_.width || frame.color.rows != options_.height)) {
      throw InputError("--camera " + source_ + ": gives " + std::to_string(frame.color.cols) + " x " +
                       std::to_string(frame.color.rows) + " frames, but the rig's intrinsics are for " +
                       std::to_string(options_.width) + " x " + std::to_string(options_.height));
    }
    if (frame.color.type() != CV_8UC3) frame.color.convertTo(frame.color, CV_8UC3);
    return frame;
  }

  bool has_depth() const override { return false; }
  std::string description() const override { return "VideoCapture " + source_; }

 private:
  std::string source_;
  CameraOptions options_;
  cv::VideoCapture capture_;
};

}  // namespace

OpenedCamera open_camera(const std::string& source, const CameraOptions& options) {
  if (source.rfind("sim:", 0) == 0) return open_sim_camera(source.substr(4), options);
  if (source == "openni2" || source.rfind("openni2:", 0) == 0) {
    return {open_openni2_camera(source == "openni2" ? "" : source.substr(8), options), std::nullopt};
  }
  if (source.empty()) throw InputError("--camera is empty: give sim:PRESET, openni2, a device index or a URL");
  return {std::make_unique<VideoCaptureCamera>(source, options), std::nullopt};
}

}  // namespace pantilt::capture
