#include "perennial/evaluation/text_rows.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <istream>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::evaluation {

std::string located_message(std::string_view source, std::size_t line, std::string_view message) {
  return fmt::format("{}:{}: {}", source, line, message);
}

void read_numeric_rows(std::istream& in, std::string_view source, std::size_t columns,
                       const std::function<void(std::span<const double>, std::size_t)>& on_row) {
  std::string line;
  std::vector<double> values;
  values.reserve(columns);
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();  // files written on Windows
    const std::size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    values.clear();
    const char* p = line.data() + first;
    const char* const end = line.data() + line.size();
    while (p < end) {
      double v = 0.0;
      const auto [next, ec] = std::from_chars(p, end, v);
      if (ec != std::errc{} || (next < end && *next != ' ' && *next != '\t')) {
        const char* token_end = p;
        while (token_end < end && *token_end != ' ' && *token_end != '\t') ++token_end;
        throw InputError(located_message(
            source, number, fmt::format("not a number: '{}'", std::string_view(p, token_end - p))));
      }
      if (!std::isfinite(v)) throw InputError(located_message(source, number, "non-finite value"));
      values.push_back(v);
      p = next;
      while (p < end && (*p == ' ' || *p == '\t')) ++p;
    }
    if (values.size() != columns)
      throw InputError(located_message(source, number,
                                       fmt::format("expected {} values, found {}", columns, values.size())));
    on_row(values, number);
  }
  if (in.bad()) throw InputError(fmt::format("{}: read error", source));
}

}  // namespace perennial::evaluation
