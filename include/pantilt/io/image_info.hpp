/// @file image_info.hpp
/// An image file's header read before it is decoded: its size, bit depth and channels, for
/// each format a dataset's frames may be (so that a size no camera has is refused without
/// decoding gigabytes, and a depth image that is not 16-bit is told as such).
#pragma once

#include <filesystem>

namespace pantilt::io {

/// The image files a dataset's colour frames may be (each read by OpenCV): their headers are
/// read here first. Depth frames are 16-bit single-channel PNG or TIFF.
inline constexpr const char* kImageFormats = "PNG, JPEG, BMP, TIFF, WebP or PNM";

/// What an image file's header says (width, height, bit depth per channel, channels), read
/// before the image is decoded (a size no camera has is refused without decoding gigabytes).
struct ImageInfo {
  int width = 0;
  int height = 0;
  int bit_depth = 0;
  int channels = 0;
  const char* format = "PNG";  ///< "PNG", "JPEG", "BMP", "TIFF", "WebP" or "PNM"
};
/// A PNG's header; InputError naming the file when it is not a PNG, FileError when it cannot
/// be read.
ImageInfo read_png_info(const std::filesystem::path& path);
/// The header of an image of any of kImageFormats (a JPEG's start-of-frame segment, a TIFF's
/// first image directory); InputError naming the file when it is none of them or its header
/// is cut short, FileError when it cannot be read.
ImageInfo read_image_info(const std::filesystem::path& path);

}  // namespace pantilt::io
