/// @file targets.hpp
/// What a tracker can follow (tracking.hpp's Detector): a coloured blob of known size (a ball, a
/// disc: its image size gives its range), or the detections a user's own detector writes, one
/// JSON line a frame (pt_track --target json reads them on stdin).
#pragma once

#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "pantilt/capture/tracking.hpp"
#include "pantilt/core/pinhole_camera.hpp"

namespace pantilt::capture {

/// The largest blob whose pixels lie within [low, high] per BGR channel (vision/blob.hpp); its
/// range along the ray from its diameter (m) and the camera's focal length; with depth in the
/// frame, the depth at its centre instead.
Detector blob_detector(const cv::Scalar& low_bgr, const cv::Scalar& high_bgr, double diameter_m, const PinholeCamera& camera,
                       double depth_scale_m = 0.001);

/// An ArUco or AprilTag marker (OpenCV's aruco module) of side `side_m` (the black square's):
/// dictionary "4X4_50", "5X5_100", "6X6_250", "ARUCO_ORIGINAL", "APRILTAG_16h5", "APRILTAG_25h9"
/// or "APRILTAG_36h11"; `id` the one to follow (-1: the first found). Its centre (where
/// its diagonals cross) and its range from its pose (solvePnP on its corners with the camera's
/// intrinsics and distortion). Throws InputError for an unknown dictionary, or when pantilt was
/// built without the aruco module.
Detector aruco_detector(const std::string& dictionary, int id, double side_m, const PinholeCamera& camera);

/// Debian's opencv-data puts OpenCV's face cascades here.
inline constexpr const char* kFaceCascade = "/usr/share/opencv4/haarcascades/haarcascade_frontalface_default.xml";

/// A face (OpenCV's Haar cascade in `cascade_file`; Debian's opencv-data has them): the largest
/// one found, its box's centre, its range from the box's width taken as `face_width_m` (about
/// 0.15 m for an adult's face across the cheeks). Throws InputError when the cascade cannot be read.
Detector face_detector(const std::string& cascade_file, double face_width_m, const PinholeCamera& camera);

/// A marker to print or render (BGR): its black square `side_px` across, in a white margin of
/// `margin_px` (a module is side_px / (bits + 2); give two modules: OpenCV's detector misses an
/// 80 px marker in a margin of one).
cv::Mat marker_image(const std::string& dictionary, int id, int side_px, int margin_px);

/// Whether this build has OpenCV's aruco module (libopencv-contrib-dev).
bool have_aruco();

/// One line of a user's detector: {"u": U, "v": V} with optional "depth_m" (along the optical
/// axis), "range_m" (along the ray) and "time_s" (the exposure, on the board's clock); `{}`,
/// `null` or an empty line: not seen in that frame.
struct DetectionLine {
  std::optional<Detection> seen;
  double time_s = std::numeric_limits<double>::quiet_NaN();
};

/// Parses one line; throws InputError naming `where` ("stdin:12") and the field.
DetectionLine parse_detection_line(const std::string& line, const std::string& where);

}  // namespace pantilt::capture
