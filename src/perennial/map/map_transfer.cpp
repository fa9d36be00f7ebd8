#include "perennial/map/map_transfer.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "perennial/core/error.hpp"
#include "perennial/map/map_location.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::map {
namespace fs = std::filesystem;

TransferStats push_map(const fs::path& folder, const std::string& uri) {
  if (!is_database_uri(uri))
    throw OptionsError(fmt::format("{}: not a database URI (postgresql://...)", uri));
  if (is_database_uri(folder.string()))
    throw OptionsError(
        fmt::format("{}: push takes a map folder first, then the database", redacted_uri(folder.string())));
  const TileStore from = TileStore::open(folder);
  TileStore to = TileStore::create(uri, from.metadata());
  if (to.generation() != 0 || !to.list().empty())
    throw OptionsError(
        fmt::format("{}: already holds a map (generation {}, {} tiles): push goes into an empty "
                    "database; vehicles update a database map with localize --map URI",
                    to.directory().string(), to.generation(), to.list().size()));
  if (fs::is_directory(folder / "stationarity"))
    spdlog::warn("{}: not pushed (a database map keeps no stationarity statistics yet)",
                 (folder / "stationarity").string());
  TransferStats s;
  to.begin_update();
  try {
    for (const TileKey& k : from.list()) {
      const Tile t = *from.load(k);
      if (t.has_mask()) {
        to.save_mask(t);
        ++s.masks;
      }
      if (from.has_occupancy(k)) {
        to.stage_occupancy(t);
        ++s.tiles;
      }
    }
    s.generation = to.commit({folder.filename().string(), "push"});
  } catch (...) {
    to.end_update();
    throw;
  }
  to.end_update();
  return s;
}

TransferStats pull_map(const std::string& uri, const fs::path& folder,
                       std::optional<std::int64_t> generation) {
  if (!is_database_uri(uri))
    throw OptionsError(fmt::format("{}: not a database URI (postgresql://...)", uri));
  if (fs::exists(folder) && !(fs::is_directory(folder) && fs::is_empty(folder)))
    throw OptionsError(fmt::format("{}: exists and is not an empty folder", folder.string()));
  const TileStore from = generation ? TileStore::open(uri, *generation) : TileStore::open(uri);
  TileStore to = TileStore::create(folder, from.metadata());
  TransferStats s;
  s.generation = from.generation();
  for (const TileKey& k : from.list()) {
    const Tile t = *from.load(k);
    if (from.has_occupancy(k)) {
      to.save_occupancy(t);  // a folder without generations: the plain file
      ++s.tiles;
    }
    if (t.has_mask()) {
      to.save_mask(t);
      ++s.masks;
    }
  }
  return s;
}

}  // namespace perennial::map
