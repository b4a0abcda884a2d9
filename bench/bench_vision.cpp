// Corner extraction speed on the synthetic `paper` preset (1920 x 1080, RGB-D):
//  1. per frame: detect_board against the SB detector at full resolution (the baseline), a
//     frame without a board with and without FAST_CHECK, a board of another size and a board
//     half out of view (detect_board, and the classic detector at full resolution as it ran
//     before), and the depth plane fits of the 70 corners;
//  2. the whole dataset from images to the calibration (read, detect, 3D, order, calibrate) on
//     1 and 2 threads.
//
//   build/release/bench/bench_vision [repeats=5]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "pantilt/calib/calibrate.hpp"
#include "pantilt/io/dataset.hpp"
#include "pantilt/pipeline/calibration_input.hpp"
#include "pantilt/render/dataset_writer.hpp"
#include "pantilt/render/render.hpp"
#include "pantilt/vision/board_detection.hpp"
#include "pantilt/vision/corners_3d.hpp"
#include "pantilt/vision/dataset_corners.hpp"
#include "bench_support.hpp"

namespace {

using namespace pantilt;

using bench::median_ms;

/// The calibrator's input from the corners found (RGB-D: the default noise model).
calib::Input input_of(const io::Dataset& d, const vision::DatasetCorners& found) {
  return pipeline::input_from_dataset(d, found, calib::NoiseModel{});
}

}  // namespace

int main(int argc, char** argv) {
  const int repeats = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
  const sim::Scenario s = sim::paper_scenario(1);
  const std::vector<sim::FrameObservation> frames = sim::observe_sweep(s);
  const render::RenderedFrame frame = render::render_frame(s, frames[5], render::RayMap(s.truth.camera));
  cv::Mat grey;
  cv::cvtColor(frame.color, grey, cv::COLOR_BGR2GRAY);
  const cv::Size pattern(s.board.cols, s.board.rows);
  const cv::Mat blank(grey.size(), CV_8UC1, cv::Scalar(128));

  std::printf("Per frame (%d x %d, median of %d):\n\n| step | ms | ratio |\n|---|---|---|\n", grey.cols, grey.rows, repeats);
  const double classic = median_ms(repeats, [&] { vision::detect_board(frame.color, s.board.cols, s.board.rows); });
  const double sb = median_ms(repeats, [&] {
    std::vector<cv::Point2f> corners;
    cv::findChessboardCornersSB(grey, pattern, corners, 0);
  });
  std::printf("| detect_board (findChessboardCorners at 960 px + cornerSubPix and the corner model at full size) | %.1f | %.3f |\n", classic, classic / sb);
  std::printf("| findChessboardCornersSB, full resolution (baseline) | %.1f | 1.000 |\n", sb);
  const double no_board = median_ms(repeats, [&] { vision::detect_board(blank, s.board.cols, s.board.rows); });
  const double no_board_slow = median_ms(std::min(repeats, 3), [&] {
    std::vector<cv::Point2f> corners;
    cv::findChessboardCorners(blank, pattern, corners, cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  });
  std::printf("| detect_board on a frame without a board | %.1f | %.3f |\n", no_board, no_board / sb);
  std::printf("| findChessboardCorners without FAST_CHECK, no board | %.1f | %.3f |\n", no_board_slow, no_board_slow / sb);
  // A board of another size in view (rig.yaml one corner off each way), and a board half out
  // of view: the classic detector's search is long at full resolution (what detect_board did
  // before it searched at 960 px), and detect_board's is bounded.
  const int smaller_cols = s.board.cols - 1;
  const int smaller_rows = s.board.rows - 1;
  const double other_size = median_ms(std::min(repeats, 3), [&] { vision::detect_board(frame.color, smaller_cols, smaller_rows); });
  const double other_size_full = median_ms(1, [&] {
    std::vector<cv::Point2f> corners;
    cv::findChessboardCorners(grey, cv::Size(smaller_cols, smaller_rows), corners,
                              cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  });
  std::printf("| detect_board, a board of another size in view | %.1f | %.3f |\n", other_size, other_size / sb);
  std::printf("| findChessboardCorners (FAST_CHECK) at full resolution, another size | %.1f | %.3f |\n", other_size_full,
              other_size_full / sb);
  const vision::BoardDetection whole = vision::detect_board(frame.color, s.board.cols, s.board.rows);
  double board_middle_x = 0.0;
  for (const Eigen::Vector2d& p : whole.pixels) board_middle_x += p.x() / double(whole.pixels.size());
  cv::Mat half_out(frame.color.size(), frame.color.type(), cv::Scalar(200, 200, 200));
  const int shift = int(board_middle_x);
  frame.color(cv::Rect(shift, 0, frame.color.cols - shift, frame.color.rows)).copyTo(half_out(cv::Rect(0, 0, frame.color.cols - shift, frame.color.rows)));
  cv::Mat half_out_grey;
  cv::cvtColor(half_out, half_out_grey, cv::COLOR_BGR2GRAY);
  const double partial = median_ms(std::min(repeats, 3), [&] { vision::detect_board(half_out, s.board.cols, s.board.rows); });
  const double partial_full = median_ms(1, [&] {
    std::vector<cv::Point2f> corners;
    cv::findChessboardCorners(half_out_grey, pattern, corners,
                              cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  });
  std::printf("| detect_board, half the board out of view | %.1f | %.3f |\n", partial, partial / sb);
  std::printf("| findChessboardCorners (FAST_CHECK) at full resolution, half out of view | %.1f | %.3f |\n", partial_full,
              partial_full / sb);
  const vision::BoardDetection detection = vision::detect_board(frame.color, s.board.cols, s.board.rows);
  vision::DepthFitOptions fit;
  fit.half_window_px = std::clamp(int(vision::corner_spacing_px(detection.pixels, s.board.cols, s.board.rows) / 3), 2, 15);
  const double depth = median_ms(repeats, [&] {
    for (const Eigen::Vector2d& p : detection.pixels) {
      vision::corner_from_depth(frame.depth, s.sensor.depth_scale_m, s.truth.camera, p, fit);
    }
  });
  std::printf("| depth plane fits of the %zu corners | %.1f | %.3f |\n\n", detection.pixels.size(), depth, depth / sb);

  // 2. The whole dataset.
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / ("pantilt-bench-vision-" + std::to_string(::getpid()));
  render::write_dataset(s, directory);
  std::printf("The whole paper dataset (%zu frames), images to calibration (median of %d):\n\n"
              "| threads | s | speed-up |\n|---|---|---|\n", frames.size(), std::min(repeats, 3));
  double one = 0.0;
  for (const unsigned threads : {1u, 2u}) {
    const double ms = median_ms(std::min(repeats, 3), [&] {
      const io::Dataset d = io::read_dataset(directory);
      vision::CornerOptions options;
      options.threads = threads;
      const vision::DatasetCorners found = vision::dataset_corners(d, options);
      calib::calibrate(input_of(d, found));
    });
    if (threads == 1) one = ms;
    std::printf("| %u | %.2f | %.2fx |\n", threads, ms / 1e3, one / ms);
  }
  std::filesystem::remove_all(directory);
  return 0;
}
