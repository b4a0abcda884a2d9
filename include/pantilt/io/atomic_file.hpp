/// @file atomic_file.hpp
/// Writing a file so that a failure never leaves half of it.
#pragma once

#include <filesystem>
#include <string>

namespace pantilt::io {

/// Writes `content` to `path` through a temporary file in the same directory, flushed to disk
/// and renamed over `path`. Throws FileError (and leaves any earlier file untouched) on failure.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace pantilt::io
