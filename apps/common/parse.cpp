#include "common/parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/io/number_format.hpp"

namespace pantilt::apps {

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
    if (!io::is_decimal_number(field)) refuse("is not a decimal number (digits, a point, an exponent: e.g. 0.25 or -1.5e-3)");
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
