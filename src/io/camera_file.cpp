// Camera intrinsics from OpenCV's and ROS's YAML files, and to OpenCV's (camera_file.hpp).
// The two formats name their fields alike; they differ in OpenCV's `%YAML:1.0` header and
// `!!opencv-matrix` tags, and ROS's `distortion_model`.
#include "pantilt/io/camera_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "pantilt/core/error.hpp"
#include "pantilt/io/atomic_file.hpp"
#include "pantilt/io/number_format.hpp"
#include "yaml_reader.hpp"

namespace pantilt::io {
namespace {

/// A matrix map {rows, cols, [dt,] data}: its row-major data, rows x cols of them.
std::vector<double> read_matrix(const YamlReader& reader, const YAML::Node& root, const std::string& key, int& rows,
                                int& cols) {
  const YAML::Node node = reader.map(root, "", key);
  rows = reader.positive_integer(node, key, "rows");
  cols = reader.positive_integer(node, key, "cols");
  if (node["dt"]) {
    const std::string dt = reader.string(node, key, "dt");
    if (dt != "d" && dt != "f") reader.fail(node["dt"], key + ".dt", "'" + dt + "': a matrix of real numbers has dt d or f");
  }
  return reader.numbers(node, key, "data", std::size_t(rows) * std::size_t(cols));
}

}  // namespace

PinholeCamera parse_camera_file(const std::string& yaml_text, const std::string& source_name) {
  const YamlReader reader(source_name);
  const YAML::Node root = reader.load(yaml_text);
  if (!root.IsMap()) throw InputError(source_name + ": not a camera file (expected image_width, camera_matrix, ...)");
  PinholeCamera camera;
  camera.width = reader.positive_integer(root, "", "image_width", kImageSideMax_px);
  camera.height = reader.positive_integer(root, "", "image_height", kImageSideMax_px);

  int rows = 0;
  int cols = 0;
  const std::vector<double> k = read_matrix(reader, root, "camera_matrix", rows, cols);
  const YAML::Node k_node = root["camera_matrix"]["data"];
  if (rows != 3 || cols != 3) {
    reader.fail(root["camera_matrix"], "camera_matrix", std::to_string(rows) + " x " + std::to_string(cols) + ": it must be 3 x 3");
  }
  const auto entry = [&](int r, int c) { return k[std::size_t(3 * r + c)]; };
  if (!(entry(0, 0) > 0.0) || !(entry(1, 1) > 0.0)) {
    reader.fail(k_node, "camera_matrix.data", "fx (row 0, col 0) and fy (row 1, col 1) must be positive");
  }
  if (entry(0, 1) != 0.0) {
    std::ostringstream what;
    what << "the skew (row 0, col 1) is " << entry(0, 1) << "; pantilt's camera model (OpenCV's) has none";
    reader.fail(k_node, "camera_matrix.data", what.str());
  }
  if (entry(1, 0) != 0.0 || entry(2, 0) != 0.0 || entry(2, 1) != 0.0 || entry(2, 2) != 1.0) {
    reader.fail(k_node, "camera_matrix.data", "not a camera matrix: its rows must be [fx 0 cx], [0 fy cy], [0 0 1]");
  }
  camera.fx = entry(0, 0);
  camera.fy = entry(1, 1);
  camera.cx = entry(0, 2);
  camera.cy = entry(1, 2);

  if (root["distortion_model"]) {
    const std::string model = reader.string(root, "", "distortion_model");
    if (model != "plumb_bob" && model != "rational_polynomial") {
      reader.fail(root["distortion_model"], "distortion_model",
                  "'" + model + "': pantilt reads plumb_bob (k1 k2 p1 p2 k3), the OpenCV model");
    }
  }
  const std::vector<double> d = read_matrix(reader, root, "distortion_coefficients", rows, cols);
  const YAML::Node d_node = root["distortion_coefficients"]["data"];
  if (rows != 1 && cols != 1) {
    reader.fail(root["distortion_coefficients"], "distortion_coefficients", "must be a single row or column");
  }
  if (d.size() < 4) {
    reader.fail(d_node, "distortion_coefficients.data", std::to_string(d.size()) + " coefficients; OpenCV's model has k1 k2 p1 p2 [k3]");
  }
  for (std::size_t i = 5; i < d.size(); ++i) {
    if (d[i] != 0.0) {
      reader.fail(d_node, "distortion_coefficients.data",
                  "coefficient " + std::to_string(i + 1) + " is not zero: pantilt's model has k1 k2 p1 p2 k3 only "
                  "(the rational, thin-prism and tilted models are not supported)");
    }
  }
  for (std::size_t i = 0; i < 5 && i < d.size(); ++i) camera.distortion[i] = d[i];
  if (const std::optional<PinholeCamera::Problem> problem = camera.problem()) {
    // The fields as this format holds them: fx, fy, cx, cy in the camera matrix.
    const bool in_matrix = problem->field != "distortion" && problem->field != "width" && problem->field != "height";
    const std::string key = in_matrix ? "camera_matrix.data" : problem->field == "distortion" ? "distortion_coefficients.data"
                                                                                             : "image_" + problem->field;
    reader.fail(in_matrix ? k_node : problem->field == "distortion" ? d_node : root[key], key,
                (in_matrix ? problem->field + " " : std::string()) + problem->what);
  }
  return camera;
}

PinholeCamera read_camera_file(const std::filesystem::path& path) { return parse_camera_file(read_text_file(path), path.string()); }

std::string format_opencv_camera(const PinholeCamera& camera) {
  const auto list = [](const std::vector<double>& values) {
    std::string text = "[ ";
    for (std::size_t i = 0; i < values.size(); ++i) text += (i > 0 ? ", " : "") + shortest_decimal(values[i]);
    return text + " ]";
  };
  const auto& [k1, k2, p1, p2, k3] = camera.distortion;
  std::ostringstream out;
  out << "%YAML:1.0\n---\n"
      << "image_width: " << camera.width << "\n"
      << "image_height: " << camera.height << "\n"
      << "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: "
      << list({camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy, 0.0, 0.0, 1.0}) << "\n"
      << "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: "
      << list({k1, k2, p1, p2, k3}) << "\n";
  return out.str();
}

void write_opencv_camera(const std::filesystem::path& path, const PinholeCamera& camera) {
  write_file_atomically(path, format_opencv_camera(camera));
}

}  // namespace pantilt::io
