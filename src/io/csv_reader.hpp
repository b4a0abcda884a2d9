// The CSV reader of frames.csv and corners.csv (not installed): one file's lines split into
// fields, each field read as what it must be (a decimal number, a pulse, a relative path, a
// whole number), with errors that name file, line and field.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace pantilt::io {

/// One CSV file's lines, split into fields, with errors that name file, line and field.
class CsvReader {
 public:
  /// `header`, or `other_header` (a longer form with optional columns) when given. A UTF-8
  /// byte order mark, CR LF line ends and empty lines are taken; a wrong header or a row of
  /// another field count is an InputError naming the line.
  CsvReader(const std::string& text, std::string source, const std::string& header, const std::string& other_header = "");

  struct Row {
    int line = 0;
    std::vector<std::string> fields;
  };
  const std::vector<Row>& rows() const { return rows_; }
  std::size_t fields() const { return split(header_).size(); }

  [[noreturn]] void fail(const Row& row, std::size_t field, const std::string& what) const;

  /// A decimal number ("1512.5", "-0.25", "1e-3"; is_decimal_number).
  double number(const Row& row, std::size_t field) const;

  /// A servo pulse: a decimal number within the firmware's hard range, 500..2500 us.
  double pulse(const Row& row, std::size_t field) const;

  /// A relative path inside the dataset directory: not absolute, no way up with "..". (An
  /// image elsewhere is reached through a symlink inside the directory.)
  std::string relative_path(const Row& row, std::size_t field) const;

  /// A whole number from `minimum` to 1e9.
  int whole_number(const Row& row, std::size_t field, int minimum) const;

 private:
  static std::vector<std::string> split(const std::string& line);

  std::string source_;
  std::string header_;
  std::vector<Row> rows_;
};

}  // namespace pantilt::io
