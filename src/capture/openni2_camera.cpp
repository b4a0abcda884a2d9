// The "openni2[:URI]" camera: colour and depth streams of an OpenNI2 device, depth registered
// to colour by the device, depth in mm. Built only when libopenni2-dev is present
// (PANTILT_HAVE_OPENNI2); compile-tested, not run here (no device).
#include "capture/cameras.hpp"
#include "pantilt/core/error.hpp"

#ifdef PANTILT_HAVE_OPENNI2
#include <OpenNI.h>

#include <opencv2/imgproc.hpp>

namespace pantilt::capture {
namespace {

std::string openni_error(const std::string& what) {
  return "--camera openni2: " + what + ": " + openni::OpenNI::getExtendedError();
}

class OpenNi2Camera : public Camera {
 public:
  OpenNi2Camera(const std::string& uri, const CameraOptions& options) : uri_(uri), options_(options) {
    if (openni::OpenNI::initialize() != openni::STATUS_OK) throw InputError(openni_error("cannot initialise OpenNI2"));
    if (device_.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK) {
      throw InputError(openni_error("cannot open " + (uri.empty() ? std::string("a device") : uri)));
    }
    start(color_, openni::SENSOR_COLOR, openni::PIXEL_FORMAT_RGB888);
    start(depth_, openni::SENSOR_DEPTH, openni::PIXEL_FORMAT_DEPTH_1_MM);
    if (device_.isImageRegistrationModeSupported(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR)) {
      device_.setImageRegistrationMode(openni::IMAGE_REGISTRATION_DEPTH_TO_COLOR);
    } else {
      throw InputError("--camera openni2: the device cannot register depth to colour; pantilt needs them registered");
    }
  }

  ~OpenNi2Camera() override {
    color_.stop();
    depth_.stop();
    color_.destroy();
    depth_.destroy();
    device_.close();
    openni::OpenNI::shutdown();
  }

  CapturedFrame grab() override {
    CapturedFrame frame;
    for (int i = 0; i <= options_.flush_frames; ++i) {
      frame.color = read(color_, CV_8UC3);
      frame.depth = read(depth_, CV_16UC1);
    }
    cv::cvtColor(frame.color, frame.color, cv::COLOR_RGB2BGR);
    return frame;
  }

  bool has_depth() const override { return true; }
  std::string description() const override { return "OpenNI2 " + (uri_.empty() ? std::string("device") : uri_); }

 private:
  void start(openni::VideoStream& stream, openni::SensorType sensor, openni::PixelFormat format) {
    if (stream.create(device_, sensor) != openni::STATUS_OK) throw InputError(openni_error("cannot create a stream"));
    openni::VideoMode mode = stream.getVideoMode();
    mode.setPixelFormat(format);
    if (options_.width > 0) mode.setResolution(options_.width, options_.height);
    if (stream.setVideoMode(mode) != openni::STATUS_OK) {
      throw InputError(openni_error("the device has no " + std::to_string(options_.width) + " x " +
                                    std::to_string(options_.height) + " mode for the rig's intrinsics"));
    }
    if (stream.start() != openni::STATUS_OK) throw InputError(openni_error("cannot start a stream"));
  }

  cv::Mat read(openni::VideoStream& stream, int type) {
    openni::VideoFrameRef ref;
    int ready = 0;
    openni::VideoStream* streams[] = {&stream};
    if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, int(options_.timeout_s * 1000)) != openni::STATUS_OK ||
        stream.readFrame(&ref) != openni::STATUS_OK) {
      throw Error(openni_error("no frame came"));
    }
    return cv::Mat(ref.getHeight(), ref.getWidth(), type, const_cast<void*>(ref.getData()), std::size_t(ref.getStrideInBytes()))
        .clone();
  }

  std::string uri_;
  CameraOptions options_;
  openni::Device device_;
  openni::VideoStream color_;
  openni::VideoStream depth_;
};

}  // namespace

std::unique_ptr<Camera> open_openni2_camera(const std::string& uri, const CameraOptions& options) {
  return std::make_unique<OpenNi2Camera>(uri, options);
}

}  // namespace pantilt::capture

#else

namespace pantilt::capture {

std::unique_ptr<Camera> open_openni2_camera(const std::string&, const CameraOptions&) {
  throw InputError("--camera openni2: this pantilt was built without OpenNI2 (install libopenni2-dev and rebuild)");
}

}  // namespace pantilt::capture

#endif
