// A coloured blob's centre and size (blob.hpp).
#include "pantilt/vision/blob.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace pantilt::vision {

std::optional<Blob> find_blob(const cv::Mat& bgr, const cv::Scalar& low, const cv::Scalar& high, double min_area_px) {
  if (bgr.empty() || bgr.type() != CV_8UC3) return std::nullopt;
  cv::Mat mask;
  cv::inRange(bgr, low, high, mask);
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int k = 1; k < count; ++k) {
    if (best == 0 || stats.at<int>(k, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = k;
  }
  if (best == 0 || stats.at<int>(best, cv::CC_STAT_AREA) < min_area_px) return std::nullopt;
  // The region and a pixel around it: each pixel weighted by the fraction of the way from the
  // background (the region's surroundings) to the blob's colour, along the channel that differs
  // most between the range's middle and the surroundings.
  const int x0 = std::max(0, stats.at<int>(best, cv::CC_STAT_LEFT) - 2);
  const int y0 = std::max(0, stats.at<int>(best, cv::CC_STAT_TOP) - 2);
  const int x1 = std::min(bgr.cols, stats.at<int>(best, cv::CC_STAT_LEFT) + stats.at<int>(best, cv::CC_STAT_WIDTH) + 2);
  const int y1 = std::min(bgr.rows, stats.at<int>(best, cv::CC_STAT_TOP) + stats.at<int>(best, cv::CC_STAT_HEIGHT) + 2);
  const cv::Mat roi = bgr(cv::Rect(x0, y0, x1 - x0, y1 - y0));
  cv::Scalar inside = cv::mean(roi, mask(cv::Rect(x0, y0, x1 - x0, y1 - y0)));
  cv::Mat outside_mask;
  cv::bitwise_not(mask(cv::Rect(x0, y0, x1 - x0, y1 - y0)), outside_mask);
  const cv::Scalar outside = cv::mean(roi, outside_mask);
  int channel = 0;
  for (int c = 1; c < 3; ++c) {
    if (std::abs(inside[c] - outside[c]) > std::abs(inside[channel] - outside[channel])) channel = c;
  }
  const double span = inside[channel] - outside[channel];
  if (std::abs(span) < 1.0) return std::nullopt;
  double weight_sum = 0.0, u_sum = 0.0, v_sum = 0.0;
  for (int r = 0; r < roi.rows; ++r) {
    const cv::Vec3b* row = roi.ptr<cv::Vec3b>(r);
    for (int c = 0; c < roi.cols; ++c) {
      const double w = std::clamp((row[c][channel] - outside[channel]) / span, 0.0, 1.0);
      weight_sum += w;
      u_sum += w * (x0 + c);
      v_sum += w * (y0 + r);
    }
  }
  if (weight_sum < min_area_px) return std::nullopt;
  Blob blob;
  blob.centre_px = Eigen::Vector2d(u_sum / weight_sum, v_sum / weight_sum);
  blob.diameter_px = 2.0 * std::sqrt(weight_sum / 3.14159265358979323846);
  return blob;
}

}  // namespace pantilt::vision
