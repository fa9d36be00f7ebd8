#pragma once
// Moving a map between a folder and a database (perennial map push / map pull, docs/fleet-map.md).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

namespace perennial::map {

struct TransferStats {
  std::size_t tiles = 0;        ///< occupancy tiles copied
  std::size_t masks = 0;        ///< mask tiles copied
  std::int64_t generation = 0;  ///< push: the database's new generation; pull: the generation written
};

/// Writes the current generation of the map folder into the database `uri` as one generation (mode
/// "push", all of its tiles or none) with its masks. The database must hold no map, or an empty one of
/// the same geometry: a push never overwrites what vehicles wrote (OptionsError).
TransferStats push_map(const std::filesystem::path& folder, const std::string& uri);
/// Writes generation N (default: HEAD) of the database map as a plain map folder at `folder` (which must
/// not exist or be empty): map.yaml, tiles/, mask/.
TransferStats pull_map(const std::string& uri, const std::filesystem::path& folder,
                       std::optional<std::int64_t> generation = std::nullopt);

}  // namespace perennial::map
