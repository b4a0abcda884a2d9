// The tools' shared command-line handling (CLI11). Include only from a tool's main.cpp: CLI11
// costs seconds of compile time per file that includes it.
#pragma once

#include <signal.h>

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

/// For options with a fixed set of values: "must be paper, desk, ... not 'dsk' (did you mean
/// 'desk'?)".
inline CLI::Validator one_of(const std::vector<std::string>& names) {
  std::string listed;
  for (std::size_t i = 0; i < names.size(); ++i) listed += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return CLI::Validator(
      [names, listed](const std::string& value) {
        if (std::find(names.begin(), names.end(), value) != names.end()) return std::string();
        return "must be " + listed + ", not '" + value + "'" + pantilt::detail::did_you_mean(value, names);
      },
      listed, "one of");
}

/// Says, for each option on the command line that `app` does not know, the nearest it does
/// ("did you mean"). Returns how many there were.
inline int name_unknown_options(const CLI::App& app, int argc, char** argv) {
  std::vector<std::string> names;
  for (const CLI::Option* option : app.get_options({})) {
    for (const std::string& name : option->get_lnames()) names.push_back("--" + name);
  }
  int unknown = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string given(argv[i]);
    if (given.rfind("--", 0) != 0 || given == "--") continue;
    const std::string name = given.substr(0, given.find('='));
    if (std::find(names.begin(), names.end(), name) != names.end()) continue;
    const std::string nearest = pantilt::detail::nearest_name(name, names);
    std::cerr << app.get_name() << ": unknown option " << name
              << (nearest.empty() ? std::string(" (--help lists them)") : ": did you mean " + nearest + "?") << "\n";
    ++unknown;
  }
  return unknown;
}

/// Parses the command line. Returns the exit code when the tool should stop now: 0 after
/// --help or --version, 2 (bad input, with CLI11's message on stderr) for a parse error, and
/// for an option it does not know the nearest it does (a misspelt --out also reads as a
/// missing one: both are said).
inline std::optional<int> parse_or_exit_code(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    name_unknown_options(app, argc, argv);
    return kExitBadInput;
  }
  return std::nullopt;
}

/// Ctrl-C and SIGTERM call `handler` (which sets the tool's flag), so that the work stops where
/// it can say what was kept: no SA_RESTART (a prompt's read returns), and a second Ctrl-C kills
/// at once (SA_RESETHAND).
inline void on_interrupt(void (*handler)(int)) {
  struct sigaction action {};
  action.sa_handler = handler;
  action.sa_flags = SA_RESETHAND;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

}  // namespace pantilt::apps
