// Camera files (io/camera_file.hpp): what OpenCV's own cv::FileStorage writes and a ROS
// camera_info file read back to the same numbers; the export reads back in OpenCV; malformed
// files are refused naming the file, the line and the field.
#include "pantilt/io/camera_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/core.hpp>

#include "pantilt/core/error.hpp"
#include "support/temp_dir.hpp"

namespace pantilt::io {
namespace {

PinholeCamera webcam() {
  PinholeCamera camera;
  camera.width = 1280;
  camera.height = 720;
  camera.fx = 912.3456789;
  camera.fy = 910.0123456;
  camera.cx = 641.25;
  camera.cy = 359.875;
  camera.distortion = {-0.2817, 0.0913, 0.00071, -0.00043, -0.0121};
  return camera;
}

void expect_same(const PinholeCamera& a, const PinholeCamera& b) {
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.fx, b.fx);
  EXPECT_EQ(a.fy, b.fy);
  EXPECT_EQ(a.cx, b.cx);
  EXPECT_EQ(a.cy, b.cy);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(a.distortion[i], b.distortion[i]) << "coefficient " << i;
}

TEST(CameraFile, WhatOpenCvsFileStorageWritesReadsBackExactly) {
  const testing::TempDir dir;
  const PinholeCamera c = webcam();
  const std::string path = (dir.path() / "opencv.yaml").string();
  {
    cv::FileStorage fs(path, cv::FileStorage::WRITE);
    fs << "image_width" << c.width << "image_height" << c.height;
    fs << "camera_matrix" << (cv::Mat_<double>(3, 3) << c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
    fs << "distortion_coefficients"
       << (cv::Mat_<double>(5, 1) << c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3], c.distortion[4]);
    fs << "avg_reprojection_error" << 0.21;  // what the calibration sample adds is ignored
  }
  expect_same(read_camera_file(path), c);
}

TEST(CameraFile, ARosCameraInfoFileReadsBack) {
  const std::string ros =
      "image_width: 1280\n"
      "image_height: 720\n"
      "camera_name: webcam\n"
      "camera_matrix:\n"
      "  rows: 3\n"
      "  cols: 3\n"
      "  data: [912.3456789, 0, 641.25, 0, 910.0123456, 359.875, 0, 0, 1]\n"
      "distortion_model: plumb_bob\n"
      "distortion_coefficients:\n"
      "  rows: 1\n"
      "  cols: 5\n"
      "  data: [-0.2817, 0.0913, 0.00071, -0.00043, -0.0121]\n"
      "rectification_matrix:\n"
      "  rows: 3\n"
      "  cols: 3\n"
      "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
      "projection_matrix:\n"
      "  rows: 3\n"
      "  cols: 4\n"
      "  data: [912.3456789, 0, 641.25, 0, 0, 910.0123456, 359.875, 0, 0, 0, 1, 0]\n";
  expect_same(parse_camera_file(ros, "camera_info.yaml"), webcam());
}

TEST(CameraFile, TheExportReadsBackInOpenCvAndHere) {
  const testing::TempDir dir;
  const PinholeCamera c = webcam();
  const std::string path = (dir.path() / "export.yaml").string();
  write_opencv_camera(path, c);
  expect_same(read_camera_file(path), c);
  cv::FileStorage fs(path, cv::FileStorage::READ);
  ASSERT_TRUE(fs.isOpened());
  cv::Mat k;
  cv::Mat d;
  fs["camera_matrix"] >> k;
  fs["distortion_coefficients"] >> d;
  EXPECT_EQ(int(fs["image_width"]), c.width);
  EXPECT_EQ(int(fs["image_height"]), c.height);
  ASSERT_EQ(k.rows, 3);
  ASSERT_EQ(k.cols, 3);
  EXPECT_EQ(k.at<double>(0, 0), c.fx);
  EXPECT_EQ(k.at<double>(1, 1), c.fy);
  EXPECT_EQ(k.at<double>(0, 2), c.cx);
  EXPECT_EQ(k.at<double>(1, 2), c.cy);
  EXPECT_EQ(k.at<double>(2, 2), 1.0);
  ASSERT_EQ(d.total(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(d.at<double>(i), c.distortion[std::size_t(i)]);
}

TEST(CameraFile, FourCoefficientsMeanK3IsZero) {
  const PinholeCamera c = parse_camera_file(
      "image_width: 640\nimage_height: 480\ncamera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n"
      "distortion_coefficients: {rows: 1, cols: 4, data: [-0.1, 0.01, 0, 0]}\n",
      "four.yaml");
  EXPECT_EQ(c.distortion[0], -0.1);
  EXPECT_EQ(c.distortion[4], 0.0);
}

struct Malformed {
  const char* name;
  const char* text;
  const char* expected;  ///< in the message, after the file name
};

class CameraFileMalformed : public ::testing::TestWithParam<Malformed> {};

TEST_P(CameraFileMalformed, IsRefusedNamingTheField) {
  const std::string head = "image_width: 640\nimage_height: 480\n";
  const std::string k = "camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n";
  const std::string d = "distortion_coefficients: {rows: 1, cols: 5, data: [0, 0, 0, 0, 0]}\n";
  std::string text = GetParam().text;
  for (const auto& [mark, part] : {std::pair<std::string, std::string>{"{HEAD}", head}, {"{K}", k}, {"{D}", d}}) {
    for (std::size_t at = text.find(mark); at != std::string::npos; at = text.find(mark)) text.replace(at, mark.size(), part);
  }
  try {
    parse_camera_file(text, "cam.yaml");
    FAIL() << "accepted: " << text;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind("cam.yaml", 0), 0u) << message;
    EXPECT_NE(message.find(GetParam().expected), std::string::npos) << message;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, CameraFileMalformed,
    ::testing::Values(
        Malformed{"no_width", "image_height: 480\n{K}{D}", "image_width"},
        Malformed{"no_matrix", "{HEAD}{D}", "camera_matrix"},
        Malformed{"matrix_3x2", "{HEAD}camera_matrix: {rows: 3, cols: 2, data: [1, 0, 0, 1, 0, 0]}\n{D}", "camera_matrix: 3 x 2"},
        Malformed{"short_data", "{HEAD}camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320]}\n{D}", "camera_matrix.data"},
        Malformed{"not_a_number", "{HEAD}camera_matrix: {rows: 3, cols: 3, data: [500, 0, abc, 0, 500, 240, 0, 0, 1]}\n{D}",
                  "camera_matrix.data[2]"},
        Malformed{"skew", "{HEAD}camera_matrix: {rows: 3, cols: 3, data: [500, 2, 320, 0, 500, 240, 0, 0, 1]}\n{D}", "skew"},
        Malformed{"negative_fx", "{HEAD}camera_matrix: {rows: 3, cols: 3, data: [-500, 0, 320, 0, 500, 240, 0, 0, 1]}\n{D}",
                  "fx"},
        Malformed{"last_row", "{HEAD}camera_matrix: {rows: 3, cols: 3, data: [500, 0, 320, 0, 500, 240, 0, 0, 2]}\n{D}",
                  "[0 0 1]"},
        Malformed{"rational_model", "{HEAD}{K}distortion_coefficients: {rows: 1, cols: 8, data: [0, 0, 0, 0, 0, 0.1, 0, 0]}\n",
                  "coefficient 6"},
        Malformed{"fisheye", "{HEAD}{K}distortion_model: equidistant\n{D}", "distortion_model"},
        Malformed{"three_coefficients", "{HEAD}{K}distortion_coefficients: {rows: 1, cols: 3, data: [0, 0, 0]}\n",
                  "3 coefficients"},
        Malformed{"bad_dt", "{HEAD}camera_matrix: {rows: 3, cols: 3, dt: u, data: [500, 0, 320, 0, 500, 240, 0, 0, 1]}\n{D}",
                  "camera_matrix.dt"}),
    [](const ::testing::TestParamInfo<Malformed>& test) { return std::string(test.param.name); });

}  // namespace
}  // namespace pantilt::io
