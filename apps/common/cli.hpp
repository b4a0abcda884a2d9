// The tools' shared command-line handling (CLI11). Include only from a tool's main.cpp: CLI11
// costs seconds of compile time per file that includes it.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>

#include "common/parse.hpp"

namespace pantilt::apps {

/// For unsigned options: CLI11 (as strtoull) would read "-1" as 2^64 - 1.
inline const CLI::Validator kNotNegative(
    [](const std::string& value) {
      return !value.empty() && value.front() == '-' ? "must be 0 or more, not " + value : std::string();
    },
    "0 or more", "not negative");

/// Parses the command line. Returns the exit code when the tool should stop now: 0 after
/// --help or --version, 2 (bad input, with CLI11's message on stderr) for a parse error.
inline std::optional<int> parse_or_exit_code(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace pantilt::apps
