/// @file dataset.hpp
/// The dataset directory (`format: pantilt-dataset/1`; see docs/dataset-format.md), as
/// written by pt_sim, by a live capture or by hand:
///   rig.yaml     camera intrinsics, board, nominal servo maps
///   frames.csv   frame,pan_us,tilt_us,color,depth[,station]   (paths relative to the dataset;
///                station: the board's placement, 0 when the column is absent)
///   corners.csv  frame,row,col,x_m,y_m,z_m          (optional: 3D corners, camera frame)
///   color/*.png, depth/*.png                         (depth: 16-bit, depth_scale_m units, 0 = none)
/// Readers stop at the first problem with an InputError naming file, line and field.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "pantilt/core/nominal_rig.hpp"
#include "pantilt/io/image_info.hpp"

namespace pantilt::io {

inline constexpr const char* kDatasetFormat = "pantilt-dataset/1";
inline constexpr const char* kFramesHeader = "frame,pan_us,tilt_us,color,depth";
/// frames.csv with the board at several stations.
inline constexpr const char* kFramesStationHeader = "frame,pan_us,tilt_us,color,depth,station";
inline constexpr const char* kCornersHeader = "frame,row,col,x_m,y_m,z_m";

/// rig.yaml: the nominal rig (core/nominal_rig.hpp; its servo maps over the hobby range
/// kHobbyMin_us..kHobbyMax_us, rig.yaml gives their rest pulses and gains) and the unit of the
/// depth images. Its camera section may give only the image size: then the intrinsics are
/// unknown (to be estimated from the sweep), and `camera` holds a nominal guess from the size
/// (nominal_camera).
struct DatasetRig : NominalRig {
  double depth_scale_m = 0.001;
  bool intrinsics_given = true;  ///< rig.yaml gave fx, fy, cx, cy (its distortion: zero when left out)
};

/// A camera of this image size with no distortion, the principal point at the centre and a
/// focal length of the image width (about 53 deg across): a start, not a calibration.
PinholeCamera nominal_camera(int width, int height);

struct DatasetFrame {
  int frame = 0;
  double pan_us = 0.0;
  double tilt_us = 0.0;
  std::string color;  ///< relative path; empty when the dataset has no images
  std::string depth;  ///< relative path; empty for RGB only
  /// Which placement of the board the frame sees; station 0 holds the rest frame.
  int station = 0;
};

struct DatasetCorner {
  int frame = 0;
  int row = 0;
  int col = 0;
  Eigen::Vector3d camera_m = Eigen::Vector3d::Zero();
};

struct Dataset {
  std::filesystem::path directory;
  DatasetRig rig;
  std::vector<DatasetFrame> frames;
  bool has_corners = false;
  std::vector<DatasetCorner> corners;
  /// Index into `frames` of the first frame with both rest pulses (the world frame), or -1.
  int rest_frame = -1;

  /// Whether frames.csv names a colour image for every frame (then the corners can be found
  /// in the images).
  bool has_images() const {
    return !frames.empty() &&
           std::all_of(frames.begin(), frames.end(), [](const DatasetFrame& f) { return !f.color.empty(); });
  }
};

struct DatasetReadOptions {
  /// A dataset without a rest frame is an error unless this is false.
  bool require_rest_frame = true;
  /// Check that every image named in frames.csv exists and is a PNG of the camera's size with
  /// the right bit depth (8-bit colour, 16-bit single-channel depth).
  bool check_images = true;
};

Dataset read_dataset(const std::filesystem::path& directory, const DatasetReadOptions& options = {});

DatasetRig parse_rig(const std::string& yaml_text, const std::string& source_name);
/// A rig.yaml on its own (a live session's description of the rig); FileError when unreadable.
DatasetRig read_rig(const std::filesystem::path& path);
/// frames.csv's frames in capture order: sorted by their frame numbers (which must not repeat),
/// whatever the rows' order.
std::vector<DatasetFrame> parse_frames(const std::string& csv_text, const std::string& source_name);
std::vector<DatasetCorner> parse_corners(const std::string& csv_text, const std::string& source_name,
                                         const DatasetRig& rig, const std::vector<DatasetFrame>& frames);

std::string format_rig(const DatasetRig& rig);
std::string format_frames(const std::vector<DatasetFrame>& frames);
std::string format_corners(const std::vector<DatasetCorner>& corners);

/// The conventional relative path of a frame's image: "color/frame_007.png".
std::string frame_image_name(const std::string& folder, int frame);

}  // namespace pantilt::io
