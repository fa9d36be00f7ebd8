#pragma once
// Where a map lives: a folder (the embedded default) or a PostgreSQL database given as a libpq URI
// (postgresql://user@host:port/db?...; docs/fleet-map.md). Every --map takes either.
#include <string>
#include <string_view>

namespace perennial::map {

/// True for "postgresql://..." and "postgres://..." (libpq's URI schemes).
[[nodiscard]] bool is_database_uri(std::string_view location);
/// The URI with its password replaced by "***", for messages and logs.
[[nodiscard]] std::string redacted_uri(std::string_view uri);
/// Throws OptionsError when `location` is a database map: "URI: `what` does not work on a database map
/// yet; `perennial map pull URI FOLDER` and use the folder". For the commands that still need a folder.
void refuse_database_map(std::string_view location, std::string_view what);

}  // namespace perennial::map
