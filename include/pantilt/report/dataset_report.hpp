/// @file dataset_report.hpp
/// A dataset's calibration as pt_calibrate prints and draws it: the summary (where the corners
/// came from, then format_summary) and the report directory (report.png on the rest frame's
/// image, report.txt). pt_calibrate and Python's str(calibration) and pantilt.report() use
/// these, so the three say the same.
#pragma once

#include <filesystem>
#include <string>

#include "pantilt/pipeline/calibrate_dataset.hpp"

namespace pantilt::io {
class AtomicWrites;
}  // namespace pantilt::io

namespace pantilt::report {

/// The corners' source line, then the calibration's summary (format_summary).
std::string dataset_summary(const pipeline::DatasetCalibration& calibrated);

/// Stages `directory`/report.png (drawn on the rest frame's colour image when the dataset has
/// images, else on a grey canvas) and `directory`/report.txt (`summary`) in `writes`, which
/// the caller commits with its other files. Throws FileError on failure.
void stage_dataset_report(io::AtomicWrites& writes, const std::filesystem::path& directory,
                          const pipeline::DatasetCalibration& calibrated, const std::string& summary);

}  // namespace pantilt::report
