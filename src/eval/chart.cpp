// draw_targeting_chart(): grouped bars of the targeting experiment's summary (see chart.hpp).
#include "pantilt/eval/chart.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"

namespace pantilt::eval {
namespace {

const cv::Scalar kInk(30, 30, 30);
const cv::Scalar kGrid(215, 215, 215);
const cv::Scalar kPaper(255, 255, 255);

/// One colour per method (BGR), the same in every chart.
cv::Scalar colour_of(Method method) {
  switch (method) {
    case Method::ideal: return {80, 80, 200};     // red
    case Method::paper: return {40, 160, 240};    // orange
    case Method::pantilt_line: return {200, 170, 110};  // light blue
    case Method::pantilt: return {170, 110, 30};  // blue
    case Method::oracle: return {140, 140, 140};  // grey
  }
  return kInk;
}

void text(cv::Mat& canvas, const std::string& line, cv::Point at, double scale = 0.5, const cv::Scalar& colour = kInk,
          bool centred = false) {
  if (centred) {
    int baseline = 0;
    const cv::Size size = cv::getTextSize(line, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &baseline);
    at.x -= size.width / 2;
  }
  cv::putText(canvas, line, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, 1, cv::LINE_AA);
}

/// A "nice" axis top and tick step for values up to `high`: 1, 2 or 5 times a power of ten.
std::pair<double, double> axis_scale(double high) {
  if (!(high > 0)) return {1.0, 0.2};
  const double rough = high / 5;
  const double power = std::pow(10.0, std::floor(std::log10(rough)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= rough) break;
  }
  return {std::ceil(high / step) * step, step};
}

struct Figure {
  const char* label;
  double Metrics::*member;
};

void draw_panel(cv::Mat& canvas, const Experiment& e, const cv::Rect& area, const char* title, const char* unit,
                const std::vector<Figure>& figures) {
  double high = 0.0;
  for (const MethodSummary& s : e.summary) {
    for (const Figure& f : figures) high = std::max(high, s.mean.*f.member + s.spread.*f.member);
  }
  const auto [top, step] = axis_scale(high * 1.08);
  const cv::Rect plot(area.x + 60, area.y + 40, area.width - 80, area.height - 90);
  text(canvas, title, cv::Point(plot.x, area.y + 22), 0.6);
  const auto y_of = [&](double value) { return plot.y + plot.height - int(std::lround(plot.height * value / top)); };
  char label[32];
  for (double v = 0.0; v <= top + step / 2; v += step) {
    const int y = y_of(v);
    cv::line(canvas, cv::Point(plot.x, y), cv::Point(plot.x + plot.width, y), kGrid, 1);
    std::snprintf(label, sizeof label, "%g", v);
    text(canvas, label, cv::Point(plot.x - 8 - 9 * int(std::string(label).size()), y + 5), 0.45);
  }
  text(canvas, unit, cv::Point(area.x + 8, plot.y - 12), 0.45);
  cv::line(canvas, cv::Point(plot.x, plot.y + plot.height), cv::Point(plot.x + plot.width, plot.y + plot.height), kInk, 1);
  cv::line(canvas, cv::Point(plot.x, plot.y), cv::Point(plot.x, plot.y + plot.height), kInk, 1);
  const double group_width = double(plot.width) / double(figures.size());
  const double bar_width = group_width * 0.8 / double(std::max<std::size_t>(1, e.summary.size()));
  for (std::size_t g = 0; g < figures.size(); ++g) {
    const double left = plot.x + group_width * (double(g) + 0.1);
    for (std::size_t m = 0; m < e.summary.size(); ++m) {
      const MethodSummary& s = e.summary[m];
      const double value = s.mean.*figures[g].member;
      const double sd = s.spread.*figures[g].member;
      const int x0 = int(left + bar_width * double(m)) + 1;
      const int x1 = int(left + bar_width * double(m + 1)) - 1;
      cv::rectangle(canvas, cv::Point(x0, y_of(value)), cv::Point(x1, y_of(0.0)), colour_of(s.method), cv::FILLED);
      if (sd > 0) {
        const int xc = (x0 + x1) / 2;
        cv::line(canvas, cv::Point(xc, y_of(value - sd)), cv::Point(xc, y_of(value + sd)), kInk, 1);
        cv::line(canvas, cv::Point(xc - 3, y_of(value + sd)), cv::Point(xc + 3, y_of(value + sd)), kInk, 1);
      }
      std::snprintf(label, sizeof label, value < 10 ? "%.2f" : "%.1f", value);
      text(canvas, label, cv::Point((x0 + x1) / 2, y_of(value + sd) - 5), 0.33, kInk, true);
    }
    text(canvas, figures[g].label, cv::Point(int(plot.x + group_width * (double(g) + 0.5)), plot.y + plot.height + 20),
         0.5, kInk, true);
  }
}

}  // namespace

cv::Mat draw_targeting_chart(const Experiment& e) {
  constexpr int kWidth = 1400;
  constexpr int kHeight = 560;
  cv::Mat canvas(kHeight, kWidth, CV_8UC3, kPaper);
  const int seeds = e.summary.empty() ? 0 : e.summary.front().seeds;
  text(canvas,
       "Targeting error on '" + e.preset + "' (" + (e.has_depth ? "RGB-D" : "RGB, 3D by PnP") + "): " +
           std::to_string(e.targets) + " targets" +
           (seeds == 1 ? std::string(" (one run)") : " x " + std::to_string(seeds) + " seeds, mean and +-1 sd"),
       cv::Point(20, 30), 0.65);
  int x = 20;
  for (const MethodSummary& s : e.summary) {
    cv::rectangle(canvas, cv::Rect(x, 44, 14, 14), colour_of(s.method), cv::FILLED);
    text(canvas, to_string(s.method), cv::Point(x + 20, 56), 0.5);
    x += 120;
  }
  const int panel_top = 70;
  const int px_width = kWidth * 3 / 7;
  draw_panel(canvas, e, cv::Rect(0, panel_top, px_width, kHeight - panel_top), "Image (px)", "px",
             {{"RMSE", &Metrics::rmse_px}, {"MAE X", &Metrics::mae_x_px}, {"MAE Y", &Metrics::mae_y_px}});
  draw_panel(canvas, e, cv::Rect(px_width, panel_top, kWidth - px_width, kHeight - panel_top), "3D (mm)", "mm",
             {{"RMSE", &Metrics::rmse_mm},
              {"MAE X", &Metrics::mae_x_mm},
              {"MAE Y", &Metrics::mae_y_mm},
              {"MAE Z", &Metrics::mae_z_mm}});
  return canvas;
}

void write_targeting_chart(const std::filesystem::path& path, const Experiment& experiment) {
  std::vector<uchar> png;
  if (!cv::imencode(".png", draw_targeting_chart(experiment), png)) {
    throw FileError(path.string() + ": cannot encode the chart as PNG");
  }
  io::write_file_atomically(path, std::string(png.begin(), png.end()));
}

}  // namespace pantilt::eval
