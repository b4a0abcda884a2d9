// The CSV reader (csv_reader.hpp).
#include "csv_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "pantilt/core/error.hpp"
#include "pantilt/core/servo_map.hpp"
#include "pantilt/io/number_format.hpp"

namespace pantilt::io {

CsvReader::CsvReader(const std::string& text, std::string source, const std::string& header, const std::string& other_header)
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
      message << source_ << ":" << row.line << ": " << row.fields.size() << " fields; expected " << fields << " ("
              << header_ << ")";
      throw InputError(message.str());
    }
  }
}

void CsvReader::fail(const Row& row, std::size_t field, const std::string& what) const {
  std::ostringstream message;
  message << source_ << ":" << row.line << ": " << split(header_)[field] << ": " << what;
  throw InputError(message.str());
}

double CsvReader::number(const Row& row, std::size_t field) const {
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

double CsvReader::pulse(const Row& row, std::size_t field) const {
  const double value = number(row, field);
  if (!(value >= kHobbyMin_us && value <= kHobbyMax_us)) {
    fail(row, field, "'" + row.fields[field] + "' is outside 500..2500 us, the pulses the firmware takes");
  }
  return value;
}

std::string CsvReader::relative_path(const Row& row, std::size_t field) const {
  const std::string& text = row.fields[field];
  const std::filesystem::path path(text);
  const std::filesystem::path normal = path.lexically_normal();
  if (path.is_absolute() || (!normal.empty() && *normal.begin() == "..")) {
    fail(row, field, "'" + text + "' leads outside the dataset directory; images are named relative to it "
                     "(link or copy them in)");
  }
  return text;
}

int CsvReader::whole_number(const Row& row, std::size_t field, int minimum) const {
  const std::string& text = row.fields[field];
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < minimum || value > 1000000000L) {
    fail(row, field, "'" + text + "' is not a whole number from " + std::to_string(minimum) + " to 1000000000");
  }
  return int(value);
}

std::vector<std::string> CsvReader::split(const std::string& line) {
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

}  // namespace pantilt::io
