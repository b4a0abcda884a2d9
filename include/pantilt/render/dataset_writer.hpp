/// @file dataset_writer.hpp
/// The synthetic rig's calibration sweep as a dataset directory (io/dataset.hpp's format):
/// rig.yaml, frames.csv, corners.csv, truth.yaml and the rendered images.
#pragma once

#include <filesystem>
#include <functional>

#include "pantilt/io/dataset.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt::render {

struct DatasetWriteOptions {
  bool images = true;
  /// Called after each frame is written (frames done, frames in all).
  std::function<void(int, int)> progress;
  /// Threads that render frames in parallel; 0: the hardware's.
  unsigned threads = 0;
  /// rig.yaml gives the camera's intrinsics; off, only the image size (a webcam nobody
  /// calibrated: the sweep must estimate them). Without intrinsics and without depth there are
  /// no 3D corners to write (PnP needs the camera), so corners.csv is left out and the images
  /// are needed.
  bool intrinsics = true;
};

/// What the rig's user knows of it, as a dataset's rig.yaml holds it: the nominal rig (its
/// servo maps over the hobby range, as rig.yaml gives them) and the depth unit.
io::DatasetRig dataset_rig(const sim::Scenario& scenario);

/// Writes the sweep as a dataset in `directory` (created; it must not exist or be empty):
/// rig.yaml, frames.csv, corners.csv (measured_corners.hpp: RGB-D the observed 3D corners, RGB
/// only PnP of the noisy pixels; see DatasetWriteOptions::intrinsics), truth.yaml (truth.hpp), and unless told otherwise
/// color/*.png and depth/*.png. Written into a temporary directory beside it and renamed into
/// place, so a failure leaves nothing half-written.
void write_dataset(const sim::Scenario& scenario, const std::filesystem::path& directory,
                   const DatasetWriteOptions& options = {});

}  // namespace pantilt::render
