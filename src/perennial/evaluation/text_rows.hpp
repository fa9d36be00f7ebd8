#pragma once
// Strict reader of whitespace-separated numeric text files (TUM, relations, `t x y theta` pose lists):
// '#' starts a comment line, blank lines are skipped, every other line must hold exactly the expected
// number of finite numbers. Errors name the source and the line.
#include <cstddef>
#include <functional>
#include <iosfwd>
#include <span>
#include <string>
#include <string_view>

namespace perennial::evaluation {

/// Calls on_row(values, line_number) for each data line. Throws perennial::InputError
/// ("<source>:<line>: ...") on a malformed line, and on_row may throw its own errors.
void read_numeric_rows(std::istream& in, std::string_view source, std::size_t columns,
                       const std::function<void(std::span<const double>, std::size_t)>& on_row);

/// "<source>:<line>: <message>", the format of every reader error.
[[nodiscard]] std::string located_message(std::string_view source, std::size_t line,
                                          std::string_view message);

}  // namespace perennial::evaluation
