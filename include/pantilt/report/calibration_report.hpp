/// @file calibration_report.hpp
/// A picture of a calibration a person would rather look at than read (OpenCV): the rest
/// frame with the corners it saw; the fitted trajectories of a few corners through each sweep
/// (projected arcs of the calibrated model) over where they were observed; both axes where
/// they pass the camera (top and side views); the per-frame RMS residual and the histogram of corner residuals;
/// the summary's key lines; and the image's coverage: every corner of the sweep where it was
/// seen, with its residual vector against the model, magnified.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::io {
class AtomicWrites;
}  // namespace pantilt::io

namespace pantilt::report {

/// `rest_image`: the rest frame's colour image (BGR), or empty for a grey canvas of the
/// camera's size (a dataset without images). `summary`: the tool's text summary.
cv::Mat draw_calibration_report(const calib::Input& input, const calib::Result& result, const cv::Mat& rest_image,
                                const std::string& summary);

/// Stages `directory`/report.png and `directory`/report.txt (the summary) in `writes`, which
/// the caller commits with its other files; creates the directory. Throws FileError on failure.
void stage_calibration_report(io::AtomicWrites& writes, const std::filesystem::path& directory, const cv::Mat& report,
                              const std::string& summary);

}  // namespace pantilt::report
