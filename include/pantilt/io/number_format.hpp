/// @file number_format.hpp
/// Numbers in pantilt's text files (and command lines): the shortest decimal that reads back
/// exactly, and the one grammar of a decimal number that readers accept.
#pragma once

#include <cctype>
#include <charconv>
#include <string>

namespace pantilt::io {

/// "1081.37", not "1081.3699999999999"; "1500", not "1.5e+03".
inline std::string shortest_decimal(double value) {
  char text[32];
  const std::to_chars_result end = std::to_chars(text, text + sizeof text, value);
  return std::string(text, end.ptr);
}

/// Whether `field` is a decimal number as people write them: an optional sign, digits with
/// an optional point (or a point and digits), an optional exponent. Not hexadecimal, inf or
/// nan, which strtod would also take.
inline bool is_decimal_number(const std::string& field) {
  std::size_t i = 0;
  const auto digits = [&] {
    const std::size_t start = i;
    while (i < field.size() && std::isdigit(static_cast<unsigned char>(field[i]))) ++i;
    return i > start;
  };
  if (i < field.size() && (field[i] == '+' || field[i] == '-')) ++i;
  bool mantissa = digits();
  if (i < field.size() && field[i] == '.') {
    ++i;
    mantissa = digits() || mantissa;
  }
  if (!mantissa) return false;
  if (i < field.size() && (field[i] == 'e' || field[i] == 'E')) {
    ++i;
    if (i < field.size() && (field[i] == '+' || field[i] == '-')) ++i;
    if (!digits()) return false;
  }
  return i == field.size();
}

}  // namespace pantilt::io
