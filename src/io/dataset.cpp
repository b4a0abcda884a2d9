// Reads and writes the dataset directory (docs/dataset-format.md): rig.yaml with yaml-cpp,
// frames.csv and corners.csv by hand, and the PNG headers of the images (no image library:
// the width, height, bit depth and colour type are in the first 26 bytes).
#include "pantilt/io/dataset.hpp"

#include <cstdio>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <map>
#include <set>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/core/sweeps.hpp"
#include "pantilt/io/number_format.hpp"
#include "yaml_reader.hpp"

namespace pantilt::io {
namespace {

/// One CSV file's lines, split into fields, with errors that name file, line and field.
class CsvReader {
 public:
  /// `header`, or `other_header` (a longer form with optional columns) when given.
  CsvReader(const std::string& text, std::string source, const std::string& header, const std::string& other_header = "")
      : source_(std::move(source)), header_(header) {
    std::istringstream lines(text);
    std::string line;
    int number = 0;
    while (std::getline(lines, line)) {
      ++number;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark
      if (number == 1) {
        if (line == other_header && !other_header.empty()) {
          header_ = other_header;
        } else if (line != header) {
          throw InputError(source_ + ":1: the header is '" + line + "'; expected '" + header + "'" +
                           (other_header.empty() ? "" : " or '" + other_header + "'"));
        }
        continue;
      }
      if (line.empty()) continue;
      rows_.push_back({number, split(line)});
    }
    if (number == 0) throw InputError(source_ + ": empty file; expected the header '" + header + "'");
    const std::size_t fields = split(header_).size();
    for (const Row& row : rows_) {
      if (row.fields.size() != fields) {
        std::ostringstream message;
        message << source_ << ":" << row.line << ": " << row.fields.size() << " fields; expected " << fields
                << " (" << header_ << ")";
        throw InputError(message.str());
      }
    }
  }

  struct Row {
    int line = 0;
    std::vector<std::string> fields;
  };
  const std::vector<Row>& rows() const { return rows_; }
  std::size_t fields() const { return split(header_).size(); }

  [[noreturn]] void fail(const Row& row, std::size_t field, const std::string& what) const {
    std::ostringstream message;
    message << source_ << ":" << row.line << ": " << split(header_)[field] << ": " << what;
    throw InputError(message.str());
  }

  /// A decimal number ("1512.5", "-0.25", "1e-3"; is_decimal_number).
  double number(const Row& row, std::size_t field) const {
    const std::string& text = row.fields[field];
    if (!is_decimal_number(text)) {
      fail(row, field, "'" + text + "' is not a decimal number");
    }
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(value)) {
      fail(row, field, "'" + text + "' is not a finite number");
    }
    return value;
  }

  /// A servo pulse: a decimal number within the firmware's hard range, 500..2500 us.
  double pulse(const Row& row, std::size_t field) const {
    const double value = number(row, field);
    if (!(value >= kHobbyMin_us && value <= kHobbyMax_us)) {
      fail(row, field, "'" + row.fields[field] + "' is outside 500..2500 us, the pulses the firmware takes");
    }
    return value;
  }

  /// A relative path inside the dataset directory: not absolute, no way up with "..". (An
  /// image elsewhere is reached through a symlink inside the directory.)
  std::string relative_path(const Row& row, std::size_t field) const {
    const std::string& text = row.fields[field];
    const std::filesystem::path path(text);
    const std::filesystem::path normal = path.lexically_normal();
    if (path.is_absolute() || (!normal.empty() && *normal.begin() == "..")) {
      fail(row, field, "'" + text + "' leads outside the dataset directory; images are named relative to it "
                       "(link or copy them in)");
    }
    return text;
  }

  int whole_number(const Row& row, std::size_t field, int minimum) const {
    const std::string& text = row.fields[field];
    char* end = nullptr;
    errno = 0;
    const long value = std::strtol(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < minimum ||
        value > 1000000000L) {
      fail(row, field, "'" + text + "' is not a whole number of at least " + std::to_string(minimum));
    }
    return int(value);
  }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> fields;
    std::size_t begin = 0;
    while (true) {
      const std::size_t comma = line.find(',', begin);
      fields.push_back(line.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin));
      if (comma == std::string::npos) break;
      begin = comma + 1;
    }
    return fields;
  }

  std::string source_;
  std::string header_;
  std::vector<Row> rows_;
};

void check_image(const std::filesystem::path& directory, const std::string& relative, const DatasetRig& rig,
                 bool depth, const std::string& where) {
  const std::filesystem::path path = directory / relative;
  std::error_code error;
  const std::filesystem::file_status status = std::filesystem::status(path, error);
  if (!std::filesystem::is_regular_file(status)) {
    const std::string what = !std::filesystem::exists(status)       ? "does not exist"
                             : std::filesystem::is_directory(status) ? "is a directory, not an image"
                                                                     : "is not a regular file (a device or a pipe), not an image";
    throw InputError(where + ": " + (depth ? "depth" : "color") + ": " + path.string() + " " + what);
  }
  const ImageInfo info = read_image_info(path);
  const std::string format = info.format;
  if (depth && format != "PNG" && format != "TIFF") {
    throw InputError(path.string() + ": a " + format +
                     " file; a depth image must be a 16-bit single-channel PNG or TIFF (lossless; named at " + where + ")");
  }
  if (info.width != rig.camera.width || info.height != rig.camera.height) {
    std::ostringstream message;
    message << path.string() << ": " << info.width << " x " << info.height << " pixels; rig.yaml's camera is "
            << rig.camera.width << " x " << rig.camera.height << " (named at " << where << ")";
    throw InputError(message.str());
  }
  if (depth && (info.bit_depth != 16 || info.channels != 1)) {
    std::ostringstream message;
    message << path.string() << ": a " << info.bit_depth << "-bit " << info.channels << "-channel " << format
            << "; a depth image must be 16-bit single-channel (named at " << where << ")";
    throw InputError(message.str());
  }
  if (!depth && info.bit_depth != 8) {
    std::ostringstream message;
    message << path.string() << ": a " << info.bit_depth << "-bit " << info.format << "; a colour image must be 8-bit (named at "
            << where << ")";
    throw InputError(message.str());
  }
}

}  // namespace

namespace {

/// An image file's first bytes, and more at any offset (TIFF keeps its header where it likes).
class HeaderBytes {
 public:
  explicit HeaderBytes(const std::filesystem::path& path) : path_(path), file_(path, std::ios::binary) {
    if (!file_) throw FileError(path.string() + ": cannot open for reading");
  }
  /// `count` bytes at `offset`; fewer at the end of the file.
  std::vector<unsigned char> at(std::uint64_t offset, std::size_t count) {
    std::vector<unsigned char> bytes(count);
    file_.clear();
    if (!file_.seekg(std::streamoff(offset))) return {};
    file_.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(count));
    bytes.resize(std::size_t(file_.gcount()));
    return bytes;
  }
  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_.string() + ": " + what); }

 private:
  std::filesystem::path path_;
  std::ifstream file_;
};

unsigned be16(const unsigned char* p) { return (unsigned(p[0]) << 8) | p[1]; }
unsigned be32(const unsigned char* p) { return (be16(p) << 16) | be16(p + 2); }
unsigned le16(const unsigned char* p) { return (unsigned(p[1]) << 8) | p[0]; }
unsigned le32(const unsigned char* p) { return (le16(p + 2) << 16) | le16(p); }

/// A side read from a header as an int; a side no image has (over 2^30) stays over any bound.
int side(std::int64_t value) { return int(std::clamp<std::int64_t>(value, 0, std::int64_t(1) << 30)); }

ImageInfo png_info(HeaderBytes& file) {
  const std::vector<unsigned char> h = file.at(0, 26);
  if (h.size() < 26 || std::string(h.begin() + 12, h.begin() + 16) != "IHDR") file.fail("not a PNG file (no header)");
  ImageInfo info;
  info.width = side(be32(&h[16]));
  info.height = side(be32(&h[20]));
  info.bit_depth = h[24];
  switch (h[25]) {  // colour type
    case 0: info.channels = 1; break;  // grey
    case 2: info.channels = 3; break;  // RGB
    case 3: info.channels = 1; break;  // palette
    case 4: info.channels = 2; break;  // grey + alpha
    case 6: info.channels = 4; break;  // RGBA
    default: file.fail("not a PNG file (unknown colour type)");
  }
  return info;
}

/// JPEG: segments of FF <marker> <16-bit length> up to the start of frame (SOF0..SOF15 but
/// DHT C4, JPG C8 and DAC CC), which holds precision, height, width, components.
ImageInfo jpeg_info(HeaderBytes& file) {
  std::uint64_t at = 2;
  for (int segments = 0; segments < 1000; ++segments) {
    const std::vector<unsigned char> marker = file.at(at, 10);
    if (marker.size() < 4 || marker[0] != 0xFF) break;
    const unsigned length = be16(&marker[2]);
    const unsigned char m = marker[1];
    if (m >= 0xC0 && m <= 0xCF && m != 0xC4 && m != 0xC8 && m != 0xCC) {
      if (length < 8 || marker.size() < 10) break;
      ImageInfo info;
      info.format = "JPEG";
      info.bit_depth = marker[4];
      info.height = int(be16(&marker[5]));
      info.width = int(be16(&marker[7]));
      info.channels = marker[9];
      return info;
    }
    if (length < 2) break;
    at += 2 + length;
  }
  file.fail("a JPEG file without a readable frame header (corrupt?)");
}

/// BMP: the file header, then the DIB header's width, height (negative: top-down) and bits
/// per pixel; OpenCV decodes every depth to 8-bit grey (palettes of grey), colour or colour
/// and alpha.
ImageInfo bmp_info(HeaderBytes& file) {
  const std::vector<unsigned char> h = file.at(0, 30);
  if (h.size() < 30) file.fail("a BMP file without its header (truncated?)");
  ImageInfo info;
  info.format = "BMP";
  const unsigned dib = le32(&h[14]);
  if (dib == 12) {  // OS/2 BITMAPCOREHEADER: 16-bit sides
    info.width = int(le16(&h[18]));
    info.height = int(le16(&h[20]));
  } else {
    info.width = side(std::int32_t(le32(&h[18])));
    info.height = side(std::abs(std::int64_t(std::int32_t(le32(&h[22])))));
  }
  const unsigned bits = dib == 12 ? le16(&h[24]) : le16(&h[28]);
  info.bit_depth = 8;
  info.channels = bits == 32 ? 4 : bits >= 15 ? 3 : 1;
  return info;
}

/// TIFF (little- or big-endian; BigTIFF is not read): the first image file directory's
/// ImageWidth (256), ImageLength (257), BitsPerSample (258) and SamplesPerPixel (277).
ImageInfo tiff_info(HeaderBytes& file) {
  const std::vector<unsigned char> h = file.at(0, 8);
  if (h.size() < 8) file.fail("a TIFF file without its header (truncated?)");
  const bool little = h[0] == 'I';
  const auto u16 = [&](const unsigned char* p) { return little ? le16(p) : be16(p); };
  const auto u32 = [&](const unsigned char* p) { return little ? le32(p) : be32(p); };
  if (u16(&h[2]) == 43) file.fail("a BigTIFF file; save it as a classic TIFF or a PNG");
  if (u16(&h[2]) != 42) file.fail("not a TIFF file (bad version)");
  const std::uint64_t directory = u32(&h[4]);
  const std::vector<unsigned char> count = file.at(directory, 2);
  if (count.size() < 2) file.fail("a TIFF file whose image directory is missing (truncated?)");
  const unsigned entries = u16(count.data());
  const std::vector<unsigned char> d = file.at(directory + 2, std::size_t(entries) * 12);
  if (d.size() < std::size_t(entries) * 12) file.fail("a TIFF file whose image directory is cut short (truncated?)");
  ImageInfo info;
  info.format = "TIFF";
  info.bit_depth = 1;
  info.channels = 1;
  for (unsigned e = 0; e < entries; ++e) {
    const unsigned char* entry = &d[std::size_t(e) * 12];
    const unsigned tag = u16(entry);
    const unsigned type = u16(entry + 2);
    // The first value: a SHORT (3) or LONG (4), held in the entry when it fits (BitsPerSample
    // per sample: its first, the samples share one depth in every image OpenCV reads).
    const auto first_value = [&]() -> std::int64_t {
      const unsigned n = u32(entry + 4);
      const unsigned size = type == 3 ? 2 : 4;
      const unsigned char* value = entry + 8;
      std::vector<unsigned char> outside;
      if (std::uint64_t(n) * size > 4) {
        outside = file.at(u32(entry + 8), size);
        if (outside.size() < size) file.fail("a TIFF file whose tag " + std::to_string(tag) + " points past its end");
        value = outside.data();
      }
      return type == 3 ? std::int64_t(u16(value)) : std::int64_t(u32(value));
    };
    if (type != 3 && type != 4) continue;
    if (tag == 256) info.width = side(first_value());
    if (tag == 257) info.height = side(first_value());
    if (tag == 258) info.bit_depth = int(std::min<std::int64_t>(first_value(), 64));
    if (tag == 277) info.channels = int(std::min<std::int64_t>(first_value(), 64));
  }
  if (info.width == 0 || info.height == 0) file.fail("a TIFF file without its image's width and length");
  return info;
}

/// WebP: a RIFF file of a lossy (VP8), lossless (VP8L) or extended (VP8X) bitstream, each
/// with its canvas size where the format puts it; always 8-bit.
ImageInfo webp_info(HeaderBytes& file) {
  const std::vector<unsigned char> h = file.at(0, 30);
  if (h.size() < 30 || std::string(h.begin() + 8, h.begin() + 12) != "WEBP") file.fail("a RIFF file that is not WebP");
  const std::string chunk(h.begin() + 12, h.begin() + 16);
  ImageInfo info;
  info.format = "WebP";
  info.bit_depth = 8;
  info.channels = 3;
  if (chunk == "VP8 ") {
    if (!(h[23] == 0x9d && h[24] == 0x01 && h[25] == 0x2a)) file.fail("a WebP file whose VP8 frame is corrupt");
    info.width = int(le16(&h[26]) & 0x3fff);
    info.height = int(le16(&h[28]) & 0x3fff);
  } else if (chunk == "VP8L") {
    if (h[20] != 0x2f) file.fail("a WebP file whose lossless stream is corrupt");
    const unsigned bits = le32(&h[21]);
    info.width = int(bits & 0x3fff) + 1;
    info.height = int((bits >> 14) & 0x3fff) + 1;
    info.channels = (bits >> 28) & 1 ? 4 : 3;
  } else if (chunk == "VP8X") {
    info.width = int(le32(&h[24]) & 0xffffff) + 1;
    info.height = int((unsigned(h[27]) | (unsigned(h[28]) << 8) | (unsigned(h[29]) << 16))) + 1;
    info.channels = h[20] & 0x10 ? 4 : 3;
  } else {
    file.fail("a WebP file of an unknown kind ('" + chunk + "')");
  }
  return info;
}

/// PNM: P1..P6, then width, height and (but for bitmaps) the largest value, as decimal
/// numbers between white space and # comments; a largest value over 255 is 16-bit.
ImageInfo pnm_info(HeaderBytes& file) {
  const std::vector<unsigned char> h = file.at(0, 1024);
  const char kind = char(h[1]);
  std::size_t at = 2;
  const auto number = [&]() -> std::int64_t {
    while (at < h.size() && (std::isspace(h[at]) || h[at] == '#')) {
      if (h[at] == '#') {
        while (at < h.size() && h[at] != '\n') ++at;
      } else {
        ++at;
      }
    }
    std::int64_t value = -1;
    while (at < h.size() && std::isdigit(h[at]) && value < (std::int64_t(1) << 40)) value = std::max<std::int64_t>(value, 0) * 10 + (h[at++] - '0');
    if (value < 0) file.fail("a PNM file whose header is not width, height and largest value");
    return value;
  };
  ImageInfo info;
  info.format = "PNM";
  info.width = side(number());
  info.height = side(number());
  const bool bitmap = kind == '1' || kind == '4';
  info.bit_depth = bitmap ? 8 : number() > 255 ? 16 : 8;
  info.channels = kind == '3' || kind == '6' ? 3 : 1;
  return info;
}

}  // namespace

ImageInfo read_png_info(const std::filesystem::path& path) {
  const ImageInfo info = read_image_info(path);
  if (std::string(info.format) != "PNG") throw InputError(path.string() + ": not a PNG file (a " + info.format + " file)");
  return info;
}

ImageInfo read_image_info(const std::filesystem::path& path) {
  HeaderBytes file(path);
  const std::vector<unsigned char> m = file.at(0, 12);
  const auto starts = [&](std::initializer_list<unsigned char> magic) {
    return m.size() >= magic.size() && std::equal(magic.begin(), magic.end(), m.begin());
  };
  if (starts({0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'})) return png_info(file);
  if (starts({0xFF, 0xD8})) return jpeg_info(file);
  if (starts({'B', 'M'})) return bmp_info(file);
  if (starts({'I', 'I', 42, 0}) || starts({'M', 'M', 0, 42}) || starts({'I', 'I', 43, 0}) || starts({'M', 'M', 0, 43})) {
    return tiff_info(file);
  }
  if (starts({'R', 'I', 'F', 'F'})) return webp_info(file);
  if (m.size() >= 3 && m[0] == 'P' && m[1] >= '1' && m[1] <= '6' && std::isspace(m[2])) return pnm_info(file);
  file.fail("not an image pantilt reads (" + std::string(kImageFormats) + ")");
}

PinholeCamera nominal_camera(int width, int height) {
  PinholeCamera camera;
  camera.width = width;
  camera.height = height;
  camera.fx = camera.fy = double(width);
  camera.cx = (width - 1) / 2.0;
  camera.cy = (height - 1) / 2.0;
  return camera;
}

DatasetRig parse_rig(const std::string& yaml_text, const std::string& source_name) {
  const YamlReader reader(source_name);
  const YAML::Node root = reader.load(yaml_text);
  reader.expect_format(root, kDatasetFormat);
  DatasetRig rig;
  const YAML::Node camera = reader.map(root, "", "camera");
  rig.intrinsics_given = camera["fx"] || camera["fy"] || camera["cx"] || camera["cy"] || camera["distortion"];
  if (rig.intrinsics_given) {
    rig.camera = read_camera(reader, root, "camera", /*distortion_optional=*/true);
  } else {
    rig.camera = nominal_camera(reader.positive_integer(camera, "camera", "width", kImageSideMax_px),
                                reader.positive_integer(camera, "camera", "height", kImageSideMax_px));
  }
  // Only depth images need it: an RGB camera's rig.yaml may leave it out (then millimetres).
  if (camera["depth_scale_m"]) rig.depth_scale_m = reader.positive_number(camera, "camera", "depth_scale_m");
  const YAML::Node board = reader.map(root, "", "board");
  const auto corners = [&](const char* key) {
    const int count = reader.positive_integer(board, "board", key, 1000);
    if (count < 3) {
      reader.fail(board[key], std::string("board.") + key,
                  std::to_string(count) + " inner corners: too small to be a board (at least 3 along each side)");
    }
    return count;
  };
  rig.board.cols = corners("cols");
  rig.board.rows = corners("rows");
  rig.board.square_m = reader.number_within(board, "board", "square_m", 1e-4, 10.0, "m: a square of 0.1 mm to 10 m");
  const YAML::Node servo = reader.map(root, "", "servo");
  const auto nominal = [&](const char* rest_key, const char* gain_key) {
    const double rest_us = reader.number(servo, "servo", rest_key);
    if (!(rest_us >= kHobbyMin_us && rest_us <= kHobbyMax_us)) {
      reader.fail(servo[rest_key], std::string("servo.") + rest_key,
                  shortest_decimal(rest_us) + " us is outside the hobby servo range 500..2500 us");
    }
    return ServoMap(rest_us, reader.number_within(servo, "servo", gain_key, 1e-6, kGainMax_rad_per_us, kGainRange), kHobbyMin_us,
                    kHobbyMax_us);
  };
  rig.pan_servo = nominal("pan_rest_us", "pan_gain_rad_per_us");
  rig.tilt_servo = nominal("tilt_rest_us", "tilt_gain_rad_per_us");
  return rig;
}

std::vector<DatasetFrame> parse_frames(const std::string& csv_text, const std::string& source_name) {
  const CsvReader csv(csv_text, source_name, kFramesHeader, kFramesStationHeader);
  std::vector<DatasetFrame> frames;
  std::map<int, int> line_of_frame;
  for (const CsvReader::Row& row : csv.rows()) {
    DatasetFrame frame;
    frame.frame = csv.whole_number(row, 0, 0);
    if (const auto [at, inserted] = line_of_frame.emplace(frame.frame, row.line); !inserted) {
      csv.fail(row, 0, "frame " + std::to_string(frame.frame) + " appears twice (also on line " +
                           std::to_string(at->second) + ")");
    }
    frame.pan_us = csv.pulse(row, 1);
    frame.tilt_us = csv.pulse(row, 2);
    frame.color = csv.relative_path(row, 3);
    frame.depth = csv.relative_path(row, 4);
    if (frame.color.empty() && !frame.depth.empty()) csv.fail(row, 3, "empty, but the frame has a depth image");
    if (csv.fields() > 5) frame.station = csv.whole_number(row, 5, 0);
    frames.push_back(frame);
  }
  if (frames.empty()) throw InputError(source_name + ": no frames (only the header)");
  return frames;
}

std::vector<DatasetCorner> parse_corners(const std::string& csv_text, const std::string& source_name,
                                         const DatasetRig& rig, const std::vector<DatasetFrame>& frames) {
  const CsvReader csv(csv_text, source_name, kCornersHeader);
  std::set<int> known_frames;
  for (const DatasetFrame& frame : frames) known_frames.insert(frame.frame);
  std::map<std::array<int, 3>, int> line_of_corner;
  std::vector<DatasetCorner> corners;
  for (const CsvReader::Row& row : csv.rows()) {
    DatasetCorner corner;
    corner.frame = csv.whole_number(row, 0, 0);
    if (known_frames.count(corner.frame) == 0) {
      csv.fail(row, 0, "frame " + std::to_string(corner.frame) + " is not in frames.csv");
    }
    corner.row = csv.whole_number(row, 1, 0);
    if (corner.row >= rig.board.rows) {
      csv.fail(row, 1, std::to_string(corner.row) + " is outside the board's rows 0.." + std::to_string(rig.board.rows - 1));
    }
    corner.col = csv.whole_number(row, 2, 0);
    if (corner.col >= rig.board.cols) {
      csv.fail(row, 2, std::to_string(corner.col) + " is outside the board's cols 0.." + std::to_string(rig.board.cols - 1));
    }
    corner.camera_m = Eigen::Vector3d(csv.number(row, 3), csv.number(row, 4), csv.number(row, 5));
    if (!(corner.camera_m.z() > 0.0)) csv.fail(row, 5, "must be positive: a corner the camera sees is in front of it");
    if (const auto [at, inserted] = line_of_corner.emplace(std::array<int, 3>{corner.frame, corner.row, corner.col}, row.line);
        !inserted) {
      csv.fail(row, 0, "corner (" + std::to_string(corner.row) + ", " + std::to_string(corner.col) + ") of frame " +
                           std::to_string(corner.frame) + " appears twice (also on line " + std::to_string(at->second) + ")");
    }
    corners.push_back(corner);
  }
  return corners;
}

DatasetRig read_rig(const std::filesystem::path& path) { return parse_rig(read_text_file(path), path.string()); }

std::string frame_image_name(const std::string& folder, int frame) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame_%03d.png", frame);
  return folder + name;
}

Dataset read_dataset(const std::filesystem::path& directory, const DatasetReadOptions& options) {
  if (!std::filesystem::is_directory(directory)) {
    throw FileError(directory.string() + ": not a dataset directory (it does not exist or is not a directory)");
  }
  Dataset dataset;
  dataset.directory = directory;
  const std::filesystem::path rig_path = directory / "rig.yaml";
  const std::filesystem::path frames_path = directory / "frames.csv";
  const std::filesystem::path corners_path = directory / "corners.csv";
  dataset.rig = parse_rig(read_text_file(rig_path), rig_path.string());
  dataset.frames = parse_frames(read_text_file(frames_path, kCsvFileMaxBytes), frames_path.string());
  dataset.has_corners = std::filesystem::exists(corners_path);
  if (dataset.has_corners) {
    dataset.corners =
        parse_corners(read_text_file(corners_path, kCsvFileMaxBytes), corners_path.string(), dataset.rig, dataset.frames);
  }
  for (std::size_t i = 0; i < dataset.frames.size(); ++i) {
    const DatasetFrame& frame = dataset.frames[i];
    const std::string where = frames_path.string() + ":" + std::to_string(i + 2);
    if (frame.color.empty() && !dataset.has_corners) {
      throw InputError(where + ": color: empty, and there is no corners.csv: the frame has nothing to calibrate from");
    }
    if (options.check_images && !frame.color.empty()) check_image(directory, frame.color, dataset.rig, false, where);
    if (options.check_images && !frame.depth.empty()) check_image(directory, frame.depth, dataset.rig, true, where);
  }
  dataset.rest_frame = split_sweeps(dataset.frames, dataset.rig.pan_servo.rest_us(), dataset.rig.tilt_servo.rest_us()).rest;
  if (dataset.rest_frame >= 0 && dataset.frames[std::size_t(dataset.rest_frame)].station != 0) {
    throw InputError(frames_path.string() + ":" + std::to_string(dataset.rest_frame + 2) + ": station: the rest frame (frame " +
                     std::to_string(dataset.frames[std::size_t(dataset.rest_frame)].frame) + ") is at station " +
                     std::to_string(dataset.frames[std::size_t(dataset.rest_frame)].station) +
                     "; the rest frame defines the world and its board is station 0");
  }
  if (dataset.rest_frame < 0 && options.require_rest_frame) {
    std::ostringstream message;
    message << frames_path.string() << ": no frame has the rest pulses (pan " << dataset.rig.pan_servo.rest_us()
            << " us, tilt " << dataset.rig.tilt_servo.rest_us()
            << " us, from rig.yaml); the rest pose defines the world frame, so a dataset needs one";
    throw InputError(message.str());
  }
  return dataset;
}

std::string format_rig(const DatasetRig& rig) {
  YAML::Emitter out;
  out << YAML::Comment("pantilt dataset: camera intrinsics (OpenCV model), the checkerboard, the nominal servo maps");
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kDatasetFormat;
  out << YAML::Key << "camera" << YAML::Value;
  if (rig.intrinsics_given) {
    emit_camera(out, rig.camera, {{"depth_scale_m", rig.depth_scale_m}});
  } else {
    out << YAML::BeginMap << YAML::Key << "width" << YAML::Value << rig.camera.width << YAML::Key << "height"
        << YAML::Value << rig.camera.height << YAML::Key << "depth_scale_m" << YAML::Value
        << shortest_decimal(rig.depth_scale_m) << YAML::EndMap;
  }
  out << YAML::Key << "board" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "cols" << YAML::Value << rig.board.cols;
  out << YAML::Key << "rows" << YAML::Value << rig.board.rows;
  out << YAML::Key << "square_m" << YAML::Value << shortest_decimal(rig.board.square_m);
  out << YAML::EndMap;
  out << YAML::Key << "servo" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "pan_rest_us" << YAML::Value << shortest_decimal(rig.pan_servo.rest_us());
  out << YAML::Key << "tilt_rest_us" << YAML::Value << shortest_decimal(rig.tilt_servo.rest_us());
  out << YAML::Key << "pan_gain_rad_per_us" << YAML::Value << shortest_decimal(rig.pan_servo.gain_rad_per_us());
  out << YAML::Key << "tilt_gain_rad_per_us" << YAML::Value << shortest_decimal(rig.tilt_servo.gain_rad_per_us());
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string format_frames(const std::vector<DatasetFrame>& frames) {
  // The station column only when the board moved: one-station datasets stay as they were.
  const bool stations = std::any_of(frames.begin(), frames.end(), [](const DatasetFrame& f) { return f.station != 0; });
  std::string text = std::string(stations ? kFramesStationHeader : kFramesHeader) + "\n";
  for (const DatasetFrame& f : frames) {
    if (f.color.find(',') != std::string::npos || f.depth.find(',') != std::string::npos) {
      throw InputError("frames.csv: image paths must not contain commas ('" + f.color + "', '" + f.depth + "')");
    }
    text += std::to_string(f.frame) + "," + shortest_decimal(f.pan_us) + "," + shortest_decimal(f.tilt_us) + "," +
            f.color + "," + f.depth + (stations ? "," + std::to_string(f.station) : "") + "\n";
  }
  return text;
}

std::string format_corners(const std::vector<DatasetCorner>& corners) {
  std::string text = std::string(kCornersHeader) + "\n";
  for (const DatasetCorner& c : corners) {
    text += std::to_string(c.frame) + "," + std::to_string(c.row) + "," + std::to_string(c.col) + "," +
            shortest_decimal(c.camera_m.x()) + "," + shortest_decimal(c.camera_m.y()) + "," +
            shortest_decimal(c.camera_m.z()) + "\n";
  }
  return text;
}

}  // namespace pantilt::io
