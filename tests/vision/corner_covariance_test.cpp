// The detector's corners (fit_corner's model of each window, started from cornerSubPix's) on
// rendered frames of the wide-lens webcam and the paper rig (rest, the pan sweep's end, a
// diagonal pose, so corners seen straight on, obliquely and through strong distortion):
// against the truth, noise-free, they must be well inside cornerSubPix's own error; and under
// fresh image noise each corner's predicted covariance (the image's noise variance times the
// detection's covariance) must match the spread of its detections.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pantilt/render/render.hpp"
#include "pantilt/vision/board_detection.hpp"

namespace pantilt::vision {
namespace {

struct CornerSpread {
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  Eigen::Matrix2d sum_outer = Eigen::Matrix2d::Zero();
  Eigen::Matrix2d predicted_sum = Eigen::Matrix2d::Zero();
  int n = 0;
  Eigen::Matrix2d covariance() const {
    const Eigen::Vector2d mean = sum / n;
    return (sum_outer - n * mean * mean.transpose()) / (n - 1);
  }
};

/// Each detected corner matched to the nearest true projection: the distances.
std::vector<double> errors_to_truth(const std::vector<Eigen::Vector2d>& pixels, const sim::FrameObservation& frame) {
  std::vector<double> errors;
  for (const Eigen::Vector2d& p : pixels) {
    double best = HUGE_VAL;
    for (const sim::CornerObservation& c : frame.corners) best = std::min(best, (c.true_pixel - p).norm());
    errors.push_back(best);
  }
  return errors;
}

double rms(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double v : values) sum += v * v;
  return std::sqrt(sum / double(values.size()));
}

TEST(CornerFit, NoiseFreeCornersLieFarCloserToTheTruthThanCornerSubPixs) {
  // Random strong lenses and the three presets' cameras, every fourth frame of the sweep
  // (straight on, turned, through the lens's edge). Noise-free, what is left is the method's
  // own error: cornerSubPix's is about 0.03 px on these renders (bilinear resampling of the
  // gradients); the model's comes from the renderer's 32 samples per edge pixel, 8-bit levels
  // and the edges' curvature through the lens, about 0.01 px.
  std::vector<sim::Scenario> scenarios = {sim::paper_scenario(1), sim::desk_scenario(1), sim::webcam_scenario(1)};
  for (const std::uint64_t seed : {1, 2, 3}) scenarios.push_back(sim::random_webcam_scenario(seed));
  for (sim::Scenario s : scenarios) {
    s.sensor.image_noise_sigma = 0.0;
    s.sensor.pixel_sigma_px = 0.0;
    s.sensor.lateral_sigma_px = 0.0;
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    const render::RayMap rays(s.truth.camera);
    std::vector<double> model;
    std::vector<double> classic;
    for (std::size_t k = 0; k < sweep.size(); k += 4) {
      const cv::Mat color = render::render_frame(s, sweep[k], rays).color;
      const BoardDetection d = detect_board(color, s.board.cols, s.board.rows);
      ASSERT_TRUE(d.found) << s.name << " frame " << k << ": " << d.reason;
      EXPECT_EQ(d.classic_corners, 0) << s.name << " frame " << k;
      const std::vector<double> e = errors_to_truth(d.pixels, sweep[k]);
      model.insert(model.end(), e.begin(), e.end());
      // cornerSubPix alone, as detect_board calls it (the same window), from the model's corners.
      cv::Mat grey;
      cv::extractChannel(color, grey, 0);
      const int half = std::clamp(int(corner_spacing_px(d.pixels, s.board.cols, s.board.rows) / 4), 2, 10);
      std::vector<cv::Point2f> points;
      for (const Eigen::Vector2d& p : d.pixels) points.emplace_back(float(p.x()), float(p.y()));
      cv::cornerSubPix(grey, points, cv::Size(half, half), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-4));
      std::vector<Eigen::Vector2d> by_cornersubpix;
      for (const cv::Point2f& p : points) by_cornersubpix.emplace_back(p.x, p.y);
      const std::vector<double> c = errors_to_truth(by_cornersubpix, sweep[k]);
      classic.insert(classic.end(), c.begin(), c.end());
    }
    std::cout << s.name << ": noise-free corners " << rms(model) << " px RMS from the truth (cornerSubPix "
              << rms(classic) << ") over " << model.size() << " corners, worst "
              << *std::max_element(model.begin(), model.end()) << " px\n";
    EXPECT_LT(rms(model), 0.02) << s.name;
    EXPECT_LT(rms(model), 0.5 * rms(classic)) << s.name;
    EXPECT_LT(*std::max_element(model.begin(), model.end()), 0.05) << s.name;
  }
}

TEST(CornerCovariance, MatchesTheSpreadOfTheDetectedCornersUnderImageNoise) {
  constexpr double kNoise = 2.0;  // grey levels, the renderer's
  constexpr int kDraws = 120;
  std::vector<double> ratios;       // each corner's spread over its prediction, per axis of the prediction
  std::vector<double> predicted;    // each corner's predicted RMS, px
  for (sim::Scenario s : {sim::webcam_scenario(1), sim::paper_scenario(1)}) {
    s.sensor.image_noise_sigma = 0.0;
    const std::vector<sim::FrameObservation> sweep = sim::observe_sweep(s);
    const render::RayMap rays(s.truth.camera);
    // Rest, the pan sweep's widest frame, and the last (a diagonal pose on the webcam).
    std::size_t widest = 0;
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      if (std::abs(sweep[k].pan_us - sweep[0].pan_us) > std::abs(sweep[widest].pan_us - sweep[0].pan_us)) widest = k;
    }
    for (const std::size_t k : {std::size_t(0), widest, sweep.size() - 1}) {
      // The renderer's grey levels (its colour image is grey), noise-free.
      cv::Mat clean;
      cv::extractChannel(render::render_frame(s, sweep[k], rays).color, clean, 0);
      clean.convertTo(clean, CV_32F);
      cv::RNG rng(std::uint64_t(1000 + k));
      std::vector<CornerSpread> spread;
      cv::Mat noise(clean.size(), CV_32F);
      cv::Mat noisy;
      for (int draw = 0; draw < kDraws; ++draw) {
        rng.fill(noise, cv::RNG::NORMAL, 0.0, kNoise);
        cv::Mat(clean + noise).convertTo(noisy, CV_8U);  // rounds and saturates, as the renderer does
        const BoardDetection d = detect_board(noisy, s.board.cols, s.board.rows);
        ASSERT_TRUE(d.found) << s.name << " frame " << k << ": " << d.reason;
        ASSERT_EQ(d.covariances.size(), d.pixels.size());
        EXPECT_EQ(d.classic_corners, 0) << s.name << " frame " << k << ": the model fits every corner";
        if (spread.empty()) spread.resize(d.pixels.size());
        // The detector's order can differ between draws: match each corner to the first draw's.
        for (std::size_t i = 0; i < d.pixels.size(); ++i) {
          std::size_t nearest = i;
          if (spread[i].n > 0 && (spread[i].sum / spread[i].n - d.pixels[i]).norm() > 1.0) {
            for (std::size_t j = 0; j < spread.size(); ++j) {
              if ((spread[j].sum / spread[j].n - d.pixels[i]).norm() < 1.0) nearest = j;
            }
          }
          CornerSpread& c = spread[nearest];
          c.sum += d.pixels[i];
          c.sum_outer += d.pixels[i] * d.pixels[i].transpose();
          c.predicted_sum += kNoise * kNoise * d.covariances[i];
          ++c.n;
        }
      }
      for (const CornerSpread& c : spread) {
        ASSERT_EQ(c.n, kDraws) << s.name << " frame " << k;
        const Eigen::Matrix2d prediction = c.predicted_sum / c.n;
        // The spread whitened by the prediction: the identity when they agree, its
        // eigenvalues the ratios of the variances along the prediction's axes.
        const Eigen::Matrix2d root_inverse = prediction.llt().matrixL().solve(Eigen::Matrix2d::Identity());
        const Eigen::Matrix2d whitened = root_inverse * c.covariance() * root_inverse.transpose();
        const Eigen::Vector2d eigenvalues = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(whitened).eigenvalues();
        ratios.push_back(eigenvalues[0]);
        ratios.push_back(eigenvalues[1]);
        predicted.push_back(std::sqrt(prediction.trace() / 2));
      }
    }
  }
  std::sort(ratios.begin(), ratios.end());
  std::sort(predicted.begin(), predicted.end());
  const double median = ratios[ratios.size() / 2];
  const double low = ratios[ratios.size() / 20];
  const double high = ratios[ratios.size() * 19 / 20];
  std::cout << "variance ratios (spread / predicted): 5 % " << low << ", median " << median << ", 95 % " << high
            << "; predicted RMS " << predicted.front() << " .. " << predicted.back() << " px over " << predicted.size()
            << " corners\n";
  // 120 draws: a variance's own sampling error is 13 % (sqrt(2 / 119)), the extremes of two
  // eigenvalues over hundreds of corners reach about twice that.
  EXPECT_NEAR(median, 1.0, 0.15);
  EXPECT_GT(low, 0.6);
  EXPECT_LT(high, 1.8);
  // The corners differ: the prediction is not one number for all.
  EXPECT_GT(predicted.back() / predicted.front(), 1.2);
}

}  // namespace
}  // namespace pantilt::vision
