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

/// A number strictly above `low` (CLI11's message then names the flag, not the option's field).
inline CLI::Validator greater_than(double low) {
  return CLI::Validator(
      [low](std::string& text) {
        double v = 0.0;
        return CLI::detail::lexical_cast(text, v) && v > low
                   ? std::string()
                   : "'" + text + "' is not a number above " + CLI::detail::to_string(low);
      },
      "NUMBER > " + CLI::detail::to_string(low), "greater than");
}

/// A number at least `low`.
inline CLI::Validator at_least(double low) {
  return CLI::Validator(
      [low](std::string& text) {
        double v = 0.0;
        return CLI::detail::lexical_cast(text, v) && v >= low
                   ? std::string()
                   : "'" + text + "' is not a number >= " + CLI::detail::to_string(low);
      },
      "NUMBER >= " + CLI::detail::to_string(low), "at least");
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
