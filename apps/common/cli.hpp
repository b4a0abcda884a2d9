// The tools' shared command-line handling (CLI11). Include only from a tool's main.cpp: CLI11
// costs seconds of compile time per file that includes it.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "pantilt/core/detail/nearest_name.hpp"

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
  } catch (const CLI::ExtrasError& e) {
    // An option CLI11 does not know: the nearest it does, as "did you mean".
    app.exit(e);
    std::vector<std::string> names;
    for (const CLI::Option* option : app.get_options({})) {
      for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
    }
    for (int i = 1; i < argc; ++i) {
      const std::string given(argv[i]);
      if (given.rfind("--", 0) != 0) continue;
      const std::string name = given.substr(0, given.find('='));
      if (std::find(names.begin(), names.end(), name) != names.end()) continue;
      const std::string nearest = pantilt::detail::nearest_name(name, names);
      std::cerr << app.get_name() << ": unknown option " << name
                << (nearest.empty() ? std::string(" (--help lists them)") : ": did you mean " + nearest + "?") << "\n";
    }
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  return std::nullopt;
}

}  // namespace pantilt::apps
