// Runs one of the project's command-line tools as a user would (through the shell), and
// captures its exit code, standard output and standard error.
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace pantilt::testing {

struct ToolRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

/// `tool arguments`, with its output kept in `scratch` (a directory the caller owns), its
/// standard input `stdin_file` (none: /dev/null).
inline ToolRun run_tool(const std::string& tool, const std::string& arguments, const std::filesystem::path& scratch,
                        const std::filesystem::path& stdin_file = "/dev/null") {
  const std::filesystem::path out = scratch / "tool-stdout.txt";
  const std::filesystem::path err = scratch / "tool-stderr.txt";
  const std::string command = tool + " " + arguments + " >" + out.string() + " 2>" + err.string() + " <" + stdin_file.string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

}  // namespace pantilt::testing
