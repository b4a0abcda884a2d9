// Tracking targets (targets.hpp): a coloured blob, and a user's detections as JSON lines.
#include "pantilt/capture/targets.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "pantilt/core/error.hpp"
#include "pantilt/io/number_format.hpp"
#include "pantilt/vision/blob.hpp"

#include <filesystem>
#include <memory>
#include <opencv2/imgproc.hpp>
#include <opencv2/objdetect.hpp>

#ifdef PANTILT_HAVE_ARUCO
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace pantilt::capture {

Detector blob_detector(const cv::Scalar& low_bgr, const cv::Scalar& high_bgr, double diameter_m, const PinholeCamera& camera,
                       double depth_scale_m) {
  if (!(diameter_m > 0.0)) throw InputError("blob target: the diameter must be positive (m)");
  const double focal_px = 0.5 * (camera.fx + camera.fy);
  return [=](const CapturedFrame& frame) -> std::optional<Detection> {
    const std::optional<vision::Blob> blob = vision::find_blob(frame.color, low_bgr, high_bgr);
    if (!blob) return std::nullopt;
    Detection d;
    d.pixel_px = blob->centre_px;
    const int u = int(std::lround(blob->centre_px.x())), v = int(std::lround(blob->centre_px.y()));
    if (!frame.depth.empty() && u >= 0 && v >= 0 && u < frame.depth.cols && v < frame.depth.rows &&
        frame.depth.at<std::uint16_t>(v, u) > 0) {
      d.depth_m = frame.depth.at<std::uint16_t>(v, u) * depth_scale_m;
    } else {
      d.range_m = vision::range_from_diameter(diameter_m, blob->diameter_px, focal_px);
    }
    return d;
  };
}

Detector face_detector(const std::string& cascade_file, double face_width_m, const PinholeCamera& camera) {
  if (!(face_width_m > 0.0)) throw InputError("face target: the face's width must be positive (m)");
  auto cascade = std::make_shared<cv::CascadeClassifier>();
  if (!std::filesystem::exists(cascade_file) || !cascade->load(cascade_file)) {
    throw InputError("face target: cannot read the cascade " + cascade_file +
                     (std::filesystem::exists(cascade_file) ? std::string(" (not an OpenCV cascade)")
                                                            : std::string(" (Debian's opencv-data installs them: sudo apt install opencv-data)")));
  }
  const double focal_px = 0.5 * (camera.fx + camera.fy);
  return [cascade, face_width_m, focal_px](const CapturedFrame& frame) -> std::optional<Detection> {
    cv::Mat grey;
    cv::cvtColor(frame.color, grey, cv::COLOR_BGR2GRAY);
    cv::equalizeHist(grey, grey);
    std::vector<cv::Rect> faces;
    cascade->detectMultiScale(grey, faces, 1.1, 5, 0, cv::Size(24, 24));
    if (faces.empty()) return std::nullopt;
    const cv::Rect& face = *std::max_element(faces.begin(), faces.end(), [](const cv::Rect& a, const cv::Rect& b) { return a.area() < b.area(); });
    Detection d;
    d.pixel_px = Eigen::Vector2d(face.x + 0.5 * face.width - 0.5, face.y + 0.5 * face.height - 0.5);
    d.range_m = focal_px * face_width_m / face.width;
    return d;
  };
}

bool have_aruco() {
#ifdef PANTILT_HAVE_ARUCO
  return true;
#else
  return false;
#endif
}

#ifdef PANTILT_HAVE_ARUCO
namespace {
/// A dictionary by its name; throws InputError naming the choices.
cv::Ptr<cv::aruco::Dictionary> dictionary_named(const std::string& dictionary) {
  const std::pair<const char*, cv::aruco::PREDEFINED_DICTIONARY_NAME> names[] = {
      {"4X4_50", cv::aruco::DICT_4X4_50}, {"5X5_100", cv::aruco::DICT_5X5_100}, {"6X6_250", cv::aruco::DICT_6X6_250},
      {"ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}, {"APRILTAG_16h5", cv::aruco::DICT_APRILTAG_16h5},
      {"APRILTAG_25h9", cv::aruco::DICT_APRILTAG_25h9}, {"APRILTAG_36h11", cv::aruco::DICT_APRILTAG_36h11}};
  std::optional<cv::aruco::PREDEFINED_DICTIONARY_NAME> chosen;
  for (const auto& [name, value] : names) {
    if (dictionary == name) chosen = value;
  }
  if (!chosen) {
    throw InputError("marker dictionary '" + dictionary +
                     "': use 4X4_50, 5X5_100, 6X6_250, ARUCO_ORIGINAL, APRILTAG_16h5, APRILTAG_25h9 or APRILTAG_36h11");
  }
  return cv::aruco::getPredefinedDictionary(*chosen);
}
}  // namespace
#endif

cv::Mat marker_image(const std::string& dictionary, int id, int side_px, int margin_px) {
#ifdef PANTILT_HAVE_ARUCO
  if (side_px < 8 || margin_px < 0) throw InputError("marker image: the side must be at least 8 px, the margin at least 0");
  cv::Mat bits, bgr;
  cv::aruco::drawMarker(dictionary_named(dictionary), id, side_px, bits, 1);
  cv::copyMakeBorder(bits, bits, margin_px, margin_px, margin_px, margin_px, cv::BORDER_CONSTANT, cv::Scalar(255));
  cv::cvtColor(bits, bgr, cv::COLOR_GRAY2BGR);
  return bgr;
#else
  (void)dictionary;
  (void)id;
  (void)side_px;
  (void)margin_px;
  throw InputError("markers need OpenCV's aruco module (libopencv-contrib-dev): this pantilt was built without it");
#endif
}

Detector aruco_detector(const std::string& dictionary, int id, double side_m, const PinholeCamera& camera) {
  if (!(side_m > 0.0)) throw InputError("marker target: the side must be positive (m)");
#ifdef PANTILT_HAVE_ARUCO
  const cv::Ptr<cv::aruco::Dictionary> dict = dictionary_named(dictionary);
  cv::Ptr<cv::aruco::DetectorParameters> parameters = cv::aruco::DetectorParameters::create();
  parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
  const cv::Matx33d k(camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1);
  const std::vector<double> distortion(camera.distortion.begin(), camera.distortion.end());
  return [=](const CapturedFrame& frame) -> std::optional<Detection> {
    std::vector<std::vector<cv::Point2f>> corners;
    std::vector<int> ids;
    cv::aruco::detectMarkers(frame.color, dict, corners, ids, parameters);
    for (std::size_t k_marker = 0; k_marker < ids.size(); ++k_marker) {
      if (id >= 0 && ids[k_marker] != id) continue;
      const std::vector<cv::Point2f>& c = corners[k_marker];
      // The centre: where the diagonals (corner 0 to 2, 1 to 3) cross.
      const Eigen::Vector2d a(c[0].x, c[0].y), b(c[2].x, c[2].y), p(c[1].x, c[1].y), q(c[3].x, c[3].y);
      Eigen::Matrix2d m;
      m << b - a, p - q;
      if (std::abs(m.determinant()) < 1e-9) continue;
      const Eigen::Vector2d st = m.colPivHouseholderQr().solve(p - a);
      Detection d;
      d.pixel_px = a + st[0] * (b - a);
      const double h = side_m / 2;
      // (the order SOLVEPNP_IPPE_SQUARE asks for: the marker's corners clockwise from its top left)
      const std::vector<cv::Point3d> object = {{-h, h, 0}, {h, h, 0}, {h, -h, 0}, {-h, -h, 0}};
      cv::Vec3d rvec, tvec;
      if (cv::solvePnP(object, c, k, distortion, rvec, tvec, false, cv::SOLVEPNP_IPPE_SQUARE)) d.range_m = cv::norm(tvec);
      return d;
    }
    return std::nullopt;
  };
#else
  (void)dictionary;
  (void)id;
  (void)camera;
  throw InputError("marker targets need OpenCV's aruco module (libopencv-contrib-dev): this pantilt was built without it");
#endif
}

namespace {

/// A flat JSON object of numbers (or null), as a key -> value map; throws with `where`.
std::map<std::string, std::optional<double>> flat_object(const std::string& text, const std::string& where) {
  std::map<std::string, std::optional<double>> out;
  std::size_t i = 0;
  const auto skip = [&] {
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
  };
  const auto fail = [&](const std::string& what) -> void {
    throw InputError(where + ": " + what + " (a line is {\"u\": U, \"v\": V} with optional \"depth_m\", \"range_m\", "
                     "\"time_s\"; {} or null when not seen)");
  };
  skip();
  if (i == text.size() || text.compare(i, 4, "null") == 0) return out;
  if (text[i] != '{') fail("not a JSON object");
  ++i;
  skip();
  if (i < text.size() && text[i] == '}') return out;
  for (;;) {
    skip();
    if (i >= text.size() || text[i] != '"') fail("a key must be a quoted name");
    const std::size_t end = text.find('"', i + 1);
    if (end == std::string::npos) fail("a key is not closed");
    const std::string key = text.substr(i + 1, end - i - 1);
    i = end + 1;
    skip();
    if (i >= text.size() || text[i] != ':') fail("no ':' after \"" + key + "\"");
    ++i;
    skip();
    std::size_t value_end = i;
    while (value_end < text.size() && text[value_end] != ',' && text[value_end] != '}') ++value_end;
    std::string value = text.substr(i, value_end - i);
    while (!value.empty() && std::isspace(static_cast<unsigned char>(value.back()))) value.pop_back();
    if (value == "null") {
      out[key] = std::nullopt;
    } else if (io::is_decimal_number(value)) {
      out[key] = std::stod(value);
    } else {
      fail("\"" + key + "\": '" + value + "' is not a number");
    }
    i = value_end;
    if (i >= text.size()) fail("the object is not closed");
    if (text[i] == '}') break;
    ++i;
  }
  ++i;
  skip();
  if (i != text.size()) fail("text after the object");
  return out;
}

}  // namespace

DetectionLine parse_detection_line(const std::string& line, const std::string& where) {
  const std::map<std::string, std::optional<double>> fields = flat_object(line, where);
  DetectionLine out;
  const auto field = [&](const char* key) -> std::optional<double> {
    const auto f = fields.find(key);
    return f == fields.end() ? std::nullopt : f->second;
  };
  for (const auto& [key, value] : fields) {
    if (key != "u" && key != "v" && key != "depth_m" && key != "range_m" && key != "time_s") {
      throw InputError(where + ": unknown field \"" + key + "\" (u, v, depth_m, range_m, time_s)");
    }
  }
  if (const std::optional<double> t = field("time_s")) out.time_s = *t;
  const std::optional<double> u = field("u"), v = field("v");
  if (!u && !v) return out;
  if (!u || !v) throw InputError(where + ": \"u\" and \"v\" come together");
  Detection d;
  d.pixel_px = Eigen::Vector2d(*u, *v);
  if (const std::optional<double> z = field("depth_m")) {
    if (!(*z > 0.0)) throw InputError(where + ": \"depth_m\" must be positive");
    d.depth_m = *z;
  }
  if (const std::optional<double> r = field("range_m")) {
    if (!(*r > 0.0)) throw InputError(where + ": \"range_m\" must be positive");
    d.range_m = *r;
  }
  out.seen = d;
  return out;
}

}  // namespace pantilt::capture
