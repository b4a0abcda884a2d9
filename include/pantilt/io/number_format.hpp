/// @file number_format.hpp
/// Numbers in pantilt's text files: the shortest decimal that reads back exactly.
#pragma once

#include <charconv>
#include <string>

namespace pantilt::io {

/// "1081.37", not "1081.3699999999999"; "1500", not "1.5e+03".
inline std::string shortest_decimal(double value) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, value);
  return std::string(text, end.ptr);
}

}  // namespace pantilt::io
