#include "common/parse.hpp"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pantilt/core/error.hpp"

namespace pantilt::apps {

namespace {

/// Whether `field` is a decimal number as people write them: an optional sign, digits with
/// an optional point (or a point and digits), an optional exponent. Not hexadecimal, inf or
/// nan, which strtod would also take.
bool decimal(const std::string& field) {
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

}  // namespace

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& option) {
  std::vector<double> values;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string field = text.substr(begin, end - begin);
    const auto refuse = [&](const std::string& why) {
      std::ostringstream message;
      message << option << " '" << text << "': '" << field << "' " << why;
      throw InputError(message.str());
    };
    if (field.empty()) refuse("is empty: give a number");
    if (!decimal(field)) refuse("is not a decimal number (digits, a point, an exponent: e.g. 0.25 or -1.5e-3)");
    errno = 0;
    const double value = std::strtod(field.c_str(), nullptr);
    // Underflow (1e-320) is a number near zero, as written; overflow is not a number at all.
    if (!std::isfinite(value)) refuse("is too large to be a number");
    values.push_back(value);
    begin = end + 1;
  }
  if (values.size() != count) {
    std::ostringstream message;
    message << option << " '" << text << "': expected " << count << " comma-separated numbers, got "
            << values.size();
    throw InputError(message.str());
  }
  return values;
}

}  // namespace pantilt::apps
