// Parsing of the tools' command-line values ("X,Y,Z" lists), with messages that name the option.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace pantilt::apps {

/// "0.1,-0.2,2" -> {0.1, -0.2, 2}. Throws InputError naming `option` unless `text` holds
/// exactly `count` decimal numbers separated by commas (no hexadecimal, inf or nan; one too
/// large for a double is refused, one too small to tell from zero reads as written).
std::vector<double> parse_numbers(const std::string& text, std::size_t count, const std::string& option);

/// Exit codes shared by the tools.
inline constexpr int kExitOk = 0;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitUnreachable = 3;
inline constexpr int kExitDevice = 4;  ///< the board could not be reached or did not do it
inline constexpr int kExitStrict = 5;  ///< --strict and a warning: nothing written
inline constexpr int kExitInterrupted = 130;  ///< Ctrl-C (128 + SIGINT, as a shell reports it)

}  // namespace pantilt::apps
