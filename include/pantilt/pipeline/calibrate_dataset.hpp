/// @file calibrate_dataset.hpp
/// The way from a dataset directory to a calibration, as one library call: the dataset read
/// and checked, the corners found in its images (vision: in parallel, in one order, to 3D from
/// depth or by PnP) or taken from its corners.csv, the calibrator's input by the one noise rule
/// (calibration_input.hpp), the calibration (calib), and what the calibration file records.
/// pt_calibrate, pt_eval and the live session go this way; they parse options and print.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/calibration_file.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/pipeline/diagnostics.hpp"
#include "pantilt/vision/dataset_corners.hpp"

namespace pantilt::pipeline {

/// The camera's intrinsics: automatic (as given, or estimated when rig.yaml gives only the
/// image size), fixed (as given), refine (given, then refined by the bundle method), estimate
/// (from the sweep's corners by calibrateCamera even when given). Estimated intrinsics are
/// refined by the bundle method and held by the others.
enum class IntrinsicsChoice { automatic, fixed, refine, estimate };
IntrinsicsChoice intrinsics_choice_from_string(const std::string& name);  ///< auto|fixed|refine|estimate; InputError

struct DatasetOptions {
  /// The fit; its `method` and `intrinsics` follow from `method` and `intrinsics` below.
  calib::Options fit;
  /// Empty: bundle when the corners come from the images (the fit of what the camera measured,
  /// their pixels), rigid for a corners.csv (3D corners only).
  std::optional<calib::Method> method;
  IntrinsicsChoice intrinsics = IntrinsicsChoice::automatic;
  NoiseSettings noise;
  /// The camera's intrinsics instead of rig.yaml's (io/camera_file.hpp reads OpenCV's and ROS's
  /// files); its image size must be rig.yaml's.
  std::optional<PinholeCamera> camera;
  /// Use corners.csv even when the dataset has images (the images are then not checked).
  bool corners_only = false;
  /// Images: rgbd (3D from depth), rgb (PnP) or automatic (rgbd when every frame has depth).
  vision::CornerMode mode = vision::CornerMode::automatic;
  unsigned threads = 0;  ///< frames searched in parallel; 0: one per core
  /// (frames searched, frames in all), from any thread, while the board is searched for.
  std::function<void(int, int)> progress;
  /// Each frame left out (no board, cut off), naming its file, as soon as the search is done.
  std::function<void(const std::string&)> warning;
  /// Whose options the messages name (pt_calibrate's flags, or Python's keywords).
  Interface interface = Interface::command_line;
  /// Any warning (a frame left out, a misfit, a held quantity named, a move off its map) is an
  /// error: calibrate_dataset() throws StrictError instead of returning (for scripts and CI).
  bool strict = false;
};

/// A calibration that gave warnings when they were not to be taken (DatasetOptions::strict):
/// its message lists them; `warnings` holds each, phrased for the interface.
class StrictError : public Error {
 public:
  StrictError(const std::string& what, std::vector<std::string> warnings) : Error(what), warnings_(std::move(warnings)) {}
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  std::vector<std::string> warnings_;
};

/// Throws InputError, naming the option in the interface's terms, for options that cannot work
/// together or a value that cannot be used (a sigma that is not positive, refined intrinsics
/// with a method that holds the camera). detect_dataset() and calibrate_dataset() check once,
/// before any work.
void check_options(const DatasetOptions& options);

/// A dataset's corners and the calibrator's input from them.
/// The options by name, as pt_calibrate's command line and the Python module give them (the
/// same names and defaults): dataset_options() turns them into DatasetOptions.
struct DatasetChoices {
  std::string method = "auto";      ///< auto, bundle, rigid, refined, joint or linear
  std::string intrinsics = "auto";  ///< auto, fixed, refine or estimate
  std::string servo_maps = "curve";  ///< curve (bent where the moves say so) or line
  std::string noise = "auto";       ///< auto, rgbd or isotropic
  double pixel_sigma_px = 0.1;      ///< NoiseSettings::pixel_sigma_px
  double sigma_mm = 1.0;            ///< isotropic: each coordinate's sigma
  std::string mode = "auto";        ///< images: auto, rgbd or rgb
  bool corners_only = false;        ///< corners.csv even when the dataset has images
  std::string camera_file;          ///< intrinsics from an OpenCV or ROS camera file instead of rig.yaml's
  unsigned threads = 0;             ///< frames searched in parallel; 0: one per core
  Interface interface = Interface::command_line;  ///< whose options the messages name
  bool strict = false;              ///< any warning is an error (DatasetOptions::strict)
};

/// Throws InputError naming the option (in the interface's terms) and its allowed values, or
/// FileError for an unreadable camera file. No progress or warning callbacks are set.
DatasetOptions dataset_options(const DatasetChoices& choices);

struct DatasetInput {
  bool from_images = false;
  vision::DatasetCorners found;            ///< from_images: the search's frames and counts
  std::vector<io::DatasetCorner> corners;  ///< the corners calibrated from (found, or corners.csv)
  calib::Input input;
  /// given, estimated (vision::estimate_intrinsics, then `input`'s camera), or nominal (rig.yaml
  /// gives none and corners.csv needs none: a guess from the image size is recorded).
  io::CameraSource camera_source = io::CameraSource::given;
  std::optional<vision::IntrinsicsEstimate> estimate;
  /// One line: where the corners came from ("corners from the images (rgbd, depth): board
  /// found in 39 of 39 frames, 2730 corners, 0 dropped for want of depth").
  std::string source;
};

/// The corners and the input of a dataset already read (its camera as options.camera or
/// rig.yaml give it, or estimated: then the board is searched for twice, before and after).
/// Throws InputError naming the file and frame (no images and no corners.csv, an image that
/// cannot be used, no board at rest, ...).
DatasetInput dataset_input(const io::Dataset& dataset, const DatasetOptions& options = {});

/// A dataset read and its corners found (or read from corners.csv), not yet calibrated.
struct DatasetDetection {
  io::Dataset dataset;
  DatasetInput input;
};

struct DatasetCalibration : DatasetDetection {
  calib::Result result;
};

/// Reads the dataset at `directory` (with options.camera in place of rig.yaml's) and finds or
/// reads its corners: calibrate_dataset() without the fit, for checking a camera set-up
/// (pt_calibrate --detect-only). Throws as calibrate_dataset() does.
DatasetDetection detect_dataset(const std::filesystem::path& directory, const DatasetOptions& options = {});

/// detect_dataset(), then the calibration: throws
/// InputError for input that cannot give a trustworthy calibration, FileError when the dataset
/// cannot be read, Error when the fit does not converge, StrictError when options.strict and
/// anything gave a warning.
DatasetCalibration calibrate_dataset(const std::filesystem::path& directory, const DatasetOptions& options = {});

/// What the calibration file holds of it: the model, each joint's 1-sigma and the fit's
/// summary, with the tool that made it and the date (ISO 8601, UTC).
io::Calibration calibration_record(const DatasetCalibration& calibration, const std::string& tool,
                                   const std::string& date_utc);

}  // namespace pantilt::pipeline
