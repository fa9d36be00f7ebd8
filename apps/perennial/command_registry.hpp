#pragma once
// Each subcommand lives in its own cmd_*.cpp and registers itself here at start-up, so the CLI stays a
// thin layer: parse arguments, build an options struct, call the library, print.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace perennial::cli {

/// Adds a subcommand to `app`; the callback it installs runs the command and may throw.
using CommandInstaller = std::function<void(CLI::App& app)>;

inline std::vector<CommandInstaller>& command_installers() {
  static std::vector<CommandInstaller> installers;
  return installers;
}

struct RegisterCommand {
  explicit RegisterCommand(CommandInstaller installer) {
    command_installers().push_back(std::move(installer));
  }
};

/// For unsigned options (seeds): CLI11 would wrap "-1" to 2^64 - 1 silently.
inline CLI::Validator non_negative_integer() {
  return CLI::Validator(
      [](std::string& text) {
        return text.find_first_not_of("0123456789") == std::string::npos && !text.empty()
                   ? std::string()
                   : "'" + text + "' is not a non-negative integer";
      },
      "UINT", "non-negative integer");
}

/// The command line as typed (arguments shell-quoted where needed), set by main; the report shows it.
inline std::string& command_line() {
  static std::string line;
  return line;
}

/// Set by a command callback to the process exit code it wants (0 by default).
inline int& exit_code() {
  static int code = 0;
  return code;
}

}  // namespace perennial::cli
