// The report's layout: for every preset (and random rigs), and at image sizes from 320x240 to
// 4000x3000, portrait and wide, with a long summary and a long verdict, no text runs off the
// page, out of its panel, over another text or across a chart's frame; every chart has ticks
// on both axes, the per-frame chart the dataset's frame numbers and the outlier frames; a refined
// camera shades the coverage by its projection uncertainty.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/report/calibration_report.hpp"
#include "pantilt/report/calibration_summary.hpp"
#include "pantilt/sim/scenario.hpp"

namespace pantilt {
namespace {

std::string joined(const std::vector<std::string>& problems) {
  std::string text;
  for (const std::string& p : problems) text += "  " + p + "\n";
  return text;
}

struct Calibrated {
  calib::Input input;
  calib::Result result;
};

Calibrated calibrated(const sim::Scenario& scenario, const calib::Options& options = {}) {
  Calibrated c{pipeline::input_from_sweep(scenario, sim::observe_sweep(scenario)), {}};
  c.result = calib::calibrate(c.input, options);
  return c;
}

bool has_text(const report::ReportLayout& layout, const std::string& region, const std::string& text) {
  for (const report::ReportLayout::Text& t : layout.texts) {
    if (layout.regions[std::size_t(t.region)].name == region && t.text == text) return true;
  }
  return false;
}

// The summary tells a forecast only where it would help by more than a third: the camera's
// projection uncertainty, the axes' points or their directions (placement_forecast.hpp).
TEST(Summary, AForecastIsToldOnlyWhereItWouldHelpByMoreThanAThird) {
  calib::Options refined;
  refined.method = calib::Method::bundle;
  refined.intrinsics = calib::Intrinsics::refine;
  Calibrated c = calibrated(sim::random_webcam_scenario(5), refined);
  ASSERT_TRUE(c.result.camera);
  const double rms_px = c.result.camera->projection.rms_px;
  const double point_mm = calib::point_sigma_mm(c.result);
  const double direction_deg = calib::direction_sigma_deg(c.result);
  ASSERT_GT(direction_deg, 0.0);
  const std::string line = "or at this placement: 16 diagonal poses (8 frames more; live: pt_calibrate --mixed-frames 16)";
  c.result.camera->with_diagonals = calib::DiagonalForecast{16, 8, 0.9 * rms_px, 0.9 * point_mm, 0.9 * direction_deg};
  EXPECT_EQ(report::format_summary(c.result, c.input).find("or at this placement"), std::string::npos);
  c.result.camera->with_diagonals = calib::DiagonalForecast{16, 8, 0.9 * rms_px, 0.6 * point_mm, 0.9 * direction_deg};
  EXPECT_NE(report::format_summary(c.result, c.input).find(line), std::string::npos) << report::format_summary(c.result, c.input);
  c.result.camera->with_diagonals = calib::DiagonalForecast{16, 8, 0.5 * rms_px, 0.9 * point_mm, 0.9 * direction_deg};
  EXPECT_NE(report::format_summary(c.result, c.input).find(line), std::string::npos);
  c.result.camera->with_diagonals = calib::DiagonalForecast{16, 8, 0.9 * rms_px, 0.9 * point_mm, 0.6 * direction_deg};
  EXPECT_NE(report::format_summary(c.result, c.input).find(line), std::string::npos);
  c.result.camera->with_placements =
      calib::PlacementForecast{"0.5:0,1:45,1:-45", 3, 120, 0.9 * rms_px, 0.9 * point_mm, 0.9 * direction_deg};
  EXPECT_EQ(report::format_summary(c.result, c.input).find("from one board placement"), std::string::npos);
  c.result.camera->with_placements->direction_deg = 0.5 * direction_deg;
  const std::string summary = report::format_summary(c.result, c.input);
  EXPECT_NE(summary.find("from one board placement: 3 more (distance factor:turn deg 0.5:0,1:45,1:-45, 120 frames"),
            std::string::npos)
      << summary;
  char directions[128];
  std::snprintf(directions, sizeof directions, "their directions from %.4f to %.4f deg", direction_deg, 0.5 * direction_deg);
  EXPECT_NE(summary.find(directions), std::string::npos) << summary;
}

// The summary names an S-bend the sweep shows beyond 3 of its sigmas, where the servo's miss
// beyond the sweep grows as the cube of the distance; within them it says nothing.
TEST(Summary, AnSBendTheSweepShowsIsToldWithWhereItGrows) {
  Calibrated c = calibrated(sim::paper_scenario(1));
  const std::string told = "its sweep shows an S-bend of 0.150 deg (1-sigma 0.040) at ";
  c.result.pan.sweep_s_bend_deg = -0.15;
  c.result.pan.sweep_s_bend_sigma_deg = 0.04;
  const std::string summary = report::format_summary(c.result, c.input);
  EXPECT_NE(summary.find(told), std::string::npos) << summary;
  EXPECT_EQ(summary.find(told), summary.rfind("its sweep shows an S-bend")) << "told of one servo only";
  EXPECT_NE(summary.find("which grows as the cube of the\n      distance from rest: aims beyond "), std::string::npos) << summary;
  c.result.pan.sweep_s_bend_sigma_deg = 0.06;
  EXPECT_EQ(report::format_summary(c.result, c.input).find("S-bend"), std::string::npos);
}

TEST(ReportLayout, NoTextOverlapsOrIsCutForEveryPresetAndImageSize) {
  int reports = 0;
  calib::Options refined;  // the camera refined: its projection uncertainty shades the coverage
  refined.method = calib::Method::bundle;
  refined.intrinsics = calib::Intrinsics::refine;
  for (const std::string preset : {"paper", "desk", "webcam", "random", "random-webcam"}) {
    for (const std::uint64_t seed : {1u}) {
      const Calibrated c =
          preset == "random-webcam" ? calibrated(sim::scenario_by_name(preset, seed), refined) : calibrated(sim::scenario_by_name(preset, seed));
      if (preset == "random-webcam") {
        ASSERT_TRUE(c.result.camera);
      }
      const std::string summary = report::format_summary(c.result, c.input);
      report::ReportLayout layout;
      const cv::Mat page = report::draw_calibration_report(c.input, c.result, cv::Mat(), summary, &layout);
      EXPECT_EQ(layout.size, page.size());
      EXPECT_TRUE(layout_problems(layout).empty()) << preset << " " << seed << ":\n" << joined(layout_problems(layout));
      // The per-frame chart numbers its bars with the dataset's frame numbers.
      EXPECT_TRUE(has_text(layout, "residuals", std::to_string(c.result.frames.front().frame))) << preset;
      const bool shaded = std::any_of(layout.texts.begin(), layout.texts.end(), [&](const report::ReportLayout::Text& t) {
        return layout.regions[std::size_t(t.region)].name == "coverage" && t.text.rfind("shade: the camera's projection", 0) == 0;
      });
      EXPECT_EQ(shaded, preset == "random-webcam") << preset;
      ++reports;
      // The same at other image sizes, with a summary line far wider than its column, many
      // lines, and a long warning as the verdict.
      for (const auto& [width, height] : {std::pair{320, 240}, std::pair{480, 640}, std::pair{1920, 480},
                                          std::pair{4000, 3000}, std::pair{640, 480}}) {
        calib::Result resized = c.result;
        resized.model.camera.width = width;
        resized.model.camera.height = height;
        resized.warnings.push_back("a warning far longer than the page is wide, " + std::string(400, 'x'));
        std::string long_summary = summary + "a line of many words, " ;
        for (int i = 0; i < 40; ++i) long_summary += "and another word ";
        long_summary += "\n" + std::string(300, 'y') + "\n";
        for (int i = 0; i < 30; ++i) long_summary += "  line " + std::to_string(i) + "\n";
        report::ReportLayout other;
        report::draw_calibration_report(c.input, resized, cv::Mat(), long_summary, &other);
        EXPECT_TRUE(layout_problems(other).empty())
            << preset << " " << seed << " at " << width << "x" << height << ":\n" << joined(layout_problems(other));
        ++reports;
      }
    }
  }
  EXPECT_EQ(reports, 30);
}

TEST(ReportLayout, EveryChartHasTicksOnBothAxes) {
  const Calibrated c = calibrated(sim::scenario_by_name("paper", 1));
  report::ReportLayout layout;
  report::draw_calibration_report(c.input, c.result, cv::Mat(), report::format_summary(c.result, c.input), &layout);
  // Each chart frame: labels left of it (y ticks) and below it (x ticks).
  ASSERT_EQ(layout.plots.size(), 7u);  // per-frame, histogram, top, side, pan map, tilt map, noise
  for (const cv::Rect& plot : layout.plots) {
    int left = 0;
    int below = 0;
    for (const report::ReportLayout::Text& t : layout.texts) {
      const cv::Point mid = (t.box.tl() + t.box.br()) / 2;
      if (t.box.br().x <= plot.x && mid.y >= plot.y - 6 && mid.y <= plot.br().y + 6 && plot.x - t.box.br().x < 12) ++left;
      if (t.box.y >= plot.br().y && t.box.y - plot.br().y < 12 && mid.x >= plot.x - 6 && mid.x <= plot.br().x + 6) ++below;
    }
    EXPECT_GE(left, 2) << "chart at " << plot.x << "," << plot.y;
    EXPECT_GE(below, 2) << "chart at " << plot.x << "," << plot.y;
  }
}

TEST(ReportLayout, OutlierFramesAreNamedOnThePerFrameChart) {
  Calibrated c = calibrated(sim::scenario_by_name("paper", 3));
  c.result.frames[2].outlier_frame = true;
  c.result.frames[2].outliers = 20;
  report::ReportLayout layout;
  report::draw_calibration_report(c.input, c.result, cv::Mat(), "summary", &layout);
  const std::string expected = "frame (the dataset's number; red: with outlier corners); outlier frames: " +
                               std::to_string(c.result.frames[2].frame);
  EXPECT_TRUE(has_text(layout, "residuals", expected));
}

TEST(ReportLayout, TheCheckFindsWhatIsWrong) {
  report::ReportLayout layout;
  layout.size = cv::Size(100, 100);
  layout.regions = {{"a", cv::Rect(0, 0, 50, 100)}, {"b", cv::Rect(40, 0, 60, 100)}, {"c", cv::Rect(90, 90, 20, 20)}};
  layout.plots = {cv::Rect(10, 10, 20, 20)};
  layout.texts = {{"over b", cv::Rect(30, 50, 30, 10), 0}, {"under", cv::Rect(35, 52, 10, 10), 0},
                  {"across", cv::Rect(5, 15, 10, 5), 0}, {"inside", cv::Rect(20, 20, 5, 5), 0}};
  const std::vector<std::string> problems = layout_problems(layout);
  const std::string all = joined(problems);
  EXPECT_NE(all.find("panels 'a' and 'b' overlap"), std::string::npos) << all;
  EXPECT_NE(all.find("panel 'c'"), std::string::npos) << all;
  EXPECT_NE(all.find("'over b'"), std::string::npos) << all;
  EXPECT_NE(all.find("'over b' (30, 50, 30 x 10) and 'under'"), std::string::npos) << all;
  EXPECT_NE(all.find("'across' (5, 15, 10 x 5) crosses a chart's frame"), std::string::npos) << all;
  EXPECT_EQ(all.find("'inside'"), std::string::npos) << all;
}

}  // namespace
}  // namespace pantilt
