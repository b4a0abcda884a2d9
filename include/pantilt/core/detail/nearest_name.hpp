/// @file nearest_name.hpp
/// The name a misspelt one most likely meant ("rigd" -> "rigid", "--methd" -> "--method"), for
/// "did you mean" in messages: the fewest single-character edits (insert, delete, replace,
/// swap of neighbours), at most a third of the name's length (and at least 1), ties to the
/// first name listed. Plain C++: used by the tools' option parsing and the library's messages.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

namespace pantilt::detail {

/// Optimal string alignment distance, case-insensitive.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  const auto lower = [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); };
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) d[i][0] = i;
  for (std::size_t j = 0; j <= b.size(); ++j) d[0][j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1])) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

/// The nearest of `names` to `given`, or "" when none is near enough to be a misspelling.
inline std::string nearest_name(const std::string& given, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(1, given.size() / 3) + 1;
  for (const std::string& name : names) {
    const std::size_t distance = edit_distance(given, name);
    if (distance < best_distance) {
      best = name;
      best_distance = distance;
    }
  }
  return best;
}

/// " (did you mean 'rigid'?)" or "".
inline std::string did_you_mean(const std::string& given, const std::vector<std::string>& names) {
  const std::string nearest = nearest_name(given, names);
  return nearest.empty() ? std::string() : " (did you mean '" + nearest + "'?)";
}

}  // namespace pantilt::detail
