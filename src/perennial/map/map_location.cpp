#include "perennial/map/map_location.hpp"

#include <fmt/format.h>

#include "perennial/core/error.hpp"

namespace perennial::map {

bool is_database_uri(std::string_view s) {
  return s.starts_with("postgresql://") || s.starts_with("postgres://");
}

std::string redacted_uri(std::string_view uri) {
  std::string s(uri);
  // A password given as a query parameter (?password=...).
  for (std::size_t p = s.find("password="); p != std::string::npos; p = s.find("password=", p + 1)) {
    const std::size_t end = s.find('&', p);
    s.replace(p + 9, (end == std::string::npos ? s.size() : end) - p - 9, "***");
  }
  // ... or in the user info (user:password@host).
  const std::size_t scheme = s.find("://");
  if (scheme == std::string::npos) return s;
  const std::size_t start = scheme + 3;
  const std::size_t at = s.find('@', start);
  const std::size_t end = s.find_first_of("/?", start);
  if (at == std::string::npos || (end != std::string::npos && end < at)) return s;
  const std::size_t colon = s.find(':', start);
  if (colon != std::string::npos && colon < at) s.replace(colon + 1, at - colon - 1, "***");
  return s;
}

void refuse_database_map(std::string_view location, std::string_view what) {
  if (!is_database_uri(location)) return;
  throw OptionsError(fmt::format(
      "{}: `{}` does not work on a database map yet; `perennial map pull {} FOLDER` and use the folder",
      redacted_uri(location), what, redacted_uri(location)));
}

}  // namespace perennial::map
