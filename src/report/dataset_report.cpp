// A dataset's calibration summary and report directory (dataset_report.hpp).
#include "pantilt/report/dataset_report.hpp"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>

#include "pantilt/report/calibration_report.hpp"
#include "pantilt/report/calibration_summary.hpp"

namespace pantilt::report {

std::string dataset_summary(const pipeline::DatasetCalibration& calibrated) {
  return calibrated.input.source + "\n" + format_summary(calibrated.result, calibrated.input.input);
}

void stage_dataset_report(io::AtomicWrites& writes, const std::filesystem::path& directory,
                          const pipeline::DatasetCalibration& calibrated, const std::string& summary) {
  const io::Dataset& dataset = calibrated.dataset;
  const io::DatasetFrame& rest = dataset.frames[std::size_t(std::max(0, dataset.rest_frame))];
  const cv::Mat rest_image = rest.color.empty() ? cv::Mat() : cv::imread((dataset.directory / rest.color).string());
  stage_calibration_report(writes, directory, draw_calibration_report(calibrated.input.input, calibrated.result, rest_image, summary),
                           summary);
}

}  // namespace pantilt::report
