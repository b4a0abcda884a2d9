// The image headers (image_info.hpp), read by hand (no image library): PNG's IHDR, JPEG's
// start-of-frame, BMP's DIB header, TIFF's first image directory, WebP's bitstream header and
// PNM's text header.
#include "pantilt/io/image_info.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <initializer_list>
#include <string>
#include <vector>

#include "pantilt/core/error.hpp"

namespace pantilt::io {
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

}  // namespace pantilt::io
