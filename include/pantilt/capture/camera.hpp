/// @file camera.hpp
/// Cameras a live calibration session captures from (OpenCV images):
///  - "sim:PRESET[:SEED]": the synthetic rig, rendered at the pose the simulated board's
///    measured pulse widths imply (pt_fwsim publishes them to a widths file), with the
///    preset's true servos (gain, backlash, deadband, jitter) moving it: pt_fwsim and
///    pt_calibrate run the whole live loop on one machine;
///  - "openni2" or "openni2:URI": an OpenNI2 RGB-D device, depth registered to colour (only
///    when pantilt was built with libopenni2-dev; otherwise an error that says so);
///  - anything else: an OpenCV VideoCapture source, a device index ("0") or a path or URL
///    (RGB only).
#pragma once

#include <limits>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "pantilt/core/sweep_plan.hpp"
#include "pantilt/io/dataset.hpp"

namespace pantilt::capture {

struct CapturedFrame {
  cv::Mat color;  ///< CV_8UC3, BGR
  cv::Mat depth;  ///< CV_16UC1 in the rig's depth_scale_m, 0 = no reading; empty without depth
  /// When the image was exposed, on the board's clock (ServoLink::now_s), s; NaN when the
  /// camera does not say.
  double time_s = std::numeric_limits<double>::quiet_NaN();
};

class Camera {
 public:
  virtual ~Camera() = default;
  /// A frame taken now (stale buffered frames are dropped first). Throws Error naming the
  /// source when none comes.
  virtual CapturedFrame grab() = 0;
  /// A frame taken now that the dataset will not keep (a search for the board): a synthetic
  /// camera leaves it out of its truth.yaml.
  virtual CapturedFrame look() { return grab(); }
  virtual bool has_depth() const = 0;
  /// A frame a resumed session keeps from the interrupted one, at these pulses, in place of a
  /// grab: a synthetic camera accounts for it as if it had grabbed it (its servos' and noise's
  /// streams, its truth.yaml), so that the resumed dataset is the uninterrupted one's; a real
  /// camera has nothing to do.
  virtual void replay(double /*pan_us*/, double /*tilt_us*/) {}
  /// The board settled at these pulses on its way to the next frame, no frame taken there (a
  /// take-up pose below the aimed one): a synthetic camera's servos go there too, so that they
  /// arrive at the next frame's pulses from the side the real ones do; a real camera has
  /// nothing to do.
  virtual void passed_through(double /*pan_us*/, double /*tilt_us*/) {}
  /// "sim:paper (seed 1)", "VideoCapture 0", ...
  virtual std::string description() const = 0;
  /// A synthetic camera's truth.yaml for the frames grabbed so far (render/truth.hpp); empty
  /// for a real camera.
  virtual std::string truth_yaml() const { return {}; }
  /// The session asked for the board at another station: turned about pan past the last one
  /// (`placement` empty), or placed as `placement` says (BoardPlacement: nearer, turned
  /// to face the camera obliquely). A synthetic camera moves its own board there
  /// (sim::station_board) and returns true; a real camera returns false (a person moves it).
  virtual bool move_board(int /*station*/, const std::optional<BoardPlacement>& /*placement*/ = std::nullopt) {
    return false;
  }
};

struct CameraOptions {
  /// sim: the file pt_fwsim writes the measured widths to ("PAN_US TILT_US SIM_TIME_S").
  std::string widths_file;
  /// Real cameras: the image size to ask for (the rig's intrinsics are for it); 0: any.
  int width = 0;
  int height = 0;
  /// VideoCapture: frames read and dropped before the one returned (drivers buffer a few).
  int flush_frames = 4;
  /// How long to wait for a frame (or, sim, for fresh widths), s.
  double timeout_s = 5.0;
};

struct OpenedCamera {
  std::unique_ptr<Camera> camera;
  /// What the camera knows of the rig (sim: the preset's camera, board and nominal servos);
  /// empty for real cameras, whose rig the user describes in a rig.yaml.
  std::optional<io::DatasetRig> rig;
};

/// Throws InputError for a source that cannot be opened, naming it and what to do.
OpenedCamera open_camera(const std::string& source, const CameraOptions& options);

}  // namespace pantilt::capture
