/// @file chart.hpp
/// The targeting experiment as a bar chart like the paper's Figure 4 (OpenCV): two panels,
/// image errors (px: RMSE, MAE X, MAE Y) and 3D errors (mm: RMSE, MAE X, MAE Y, MAE Z), a bar
/// per method in each group with its mean over the seeds, a whisker of +-1 sd and the value.
#pragma once

#include <filesystem>
#include <opencv2/core.hpp>

#include "pantilt/eval/targeting.hpp"

namespace pantilt::eval {

cv::Mat draw_targeting_chart(const Experiment& experiment);

/// Writes the chart as a PNG, atomically; throws FileError on failure.
void write_targeting_chart(const std::filesystem::path& path, const Experiment& experiment);

}  // namespace pantilt::eval
