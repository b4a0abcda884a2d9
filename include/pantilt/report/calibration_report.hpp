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
#include <vector>

#include "pantilt/calib/calibrate.hpp"

namespace pantilt::io {
class AtomicWrites;
}  // namespace pantilt::io

namespace pantilt::report {

/// Where the report put its panels and every line of text, for checking that no text runs
/// out of its panel, under another or off the page (layout_problems).
struct ReportLayout {
  struct Region {
    std::string name;  ///< "title", "image", "residuals", "summary", "axes", "coverage", "servo maps", "noise"
    cv::Rect box;
  };
  struct Text {
    std::string text;
    cv::Rect box;  ///< the ink's box: cv::getTextSize's, from the top of the tallest glyph to below the baseline
    int region;    ///< the index of the region it belongs to
  };
  cv::Size size;                ///< the page's
  std::vector<Region> regions;  ///< disjoint
  std::vector<cv::Rect> plots;  ///< the charts' frames: a text lies wholly inside one or wholly outside
  std::vector<Text> texts;
};

/// What is wrong with a layout, a sentence each: a region off the page or over another; a
/// text off the page, out of its region, over another text or across a chart's frame.
std::vector<std::string> layout_problems(const ReportLayout& layout);

/// `rest_image`: the rest frame's colour image (BGR), or empty for a grey canvas of the
/// camera's size (a dataset without images). `summary`: the tool's text summary (wrapped to
/// its column). Every chart has ticks on both axes; the per-frame chart numbers its bars by the
/// dataset's frame numbers and names the outlier frames. `layout`, when given, receives where
/// everything went.
cv::Mat draw_calibration_report(const calib::Input& input, const calib::Result& result, const cv::Mat& rest_image,
                                const std::string& summary, ReportLayout* layout = nullptr);

/// Stages `directory`/report.png and `directory`/report.txt (the summary) in `writes`, which
/// the caller commits with its other files; creates the directory. Throws FileError on failure.
void stage_calibration_report(io::AtomicWrites& writes, const std::filesystem::path& directory, const cv::Mat& report,
                              const std::string& summary);

}  // namespace pantilt::report
