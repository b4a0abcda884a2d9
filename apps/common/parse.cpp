#include "common/parse.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "pantilt/core/error.hpp"

namespace pantilt::apps {

std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& option) {
  std::vector<double> values;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(',', begin), text.size());
    const std::string field = text.substr(begin, end - begin);
    char* stop = nullptr;
    errno = 0;
    const double value = std::strtod(field.c_str(), &stop);
    if (field.empty() || stop != field.c_str() + field.size() || errno == ERANGE || !std::isfinite(value)) {
      std::ostringstream message;
      message << option << " '" << text << "': '" << field << "' is not a finite number";
      throw InputError(message.str());
    }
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
