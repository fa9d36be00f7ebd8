#pragma once
// Generations of a map folder (docs/map-generations.md). Each drive that updates the map commits one new
// generation atomically: its changed tiles are written as new files tiles/tile_<ix>_<iy>.g<N>.png (never
// overwritten), then the manifest generations/<N>.yaml (parent, date, drive, mode, counts and the whole
// tile -> file table), then MAP/HEAD is replaced atomically to name N. A crash before the HEAD rename
// leaves the previous generation; files of an uncommitted generation are ignored (and removed by prune).
// A map folder without HEAD is generation 0: its tiles are tiles/tile_<ix>_<iy>.png, as before.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "perennial/map/tile_grid.hpp"

namespace perennial::map {

/// Tile -> file name in MAP/tiles/.
using TileTable = std::map<TileKey, std::string>;

struct GenerationInfo {
  std::int64_t generation = 0;
  std::int64_t parent = -1;  ///< the generation it was based on (-1 for generation 0)
  std::string date;          ///< UTC, ISO 8601
  std::string drive;         ///< the drive (day) that made it, if known
  std::string mode;          ///< update mode (none/all/masked/...), "rollback", "initial"
  std::uint64_t tiles_written = 0;
  std::uint64_t cells_changed = 0;
  std::int64_t rollback_of = -1;  ///< for a rollback: the generation that was HEAD before
  std::uint64_t tiles = 0;        ///< tiles in the generation
};

struct Generation {
  GenerationInfo info;
  TileTable tiles;
};

[[nodiscard]] std::string plain_tile_name(TileKey key);
[[nodiscard]] std::string generation_tile_name(TileKey key, std::int64_t generation);
/// The key of a plain tile name (tile_<ix>_<iy>.png) that round-trips exactly; std::nullopt otherwise.
[[nodiscard]] std::optional<TileKey> parse_plain_tile_name(const std::string& name);
/// The key and generation of tile_<ix>_<iy>.g<N>.png (exact round trip), std::nullopt otherwise.
[[nodiscard]] std::optional<std::pair<TileKey, std::int64_t>> parse_generation_tile_name(
    const std::string& name);

/// The plain tiles of MAP/tiles (generation 0). A name that looks like a tile but does not round-trip
/// (tile_050_0.png) is skipped with a warning.
[[nodiscard]] TileTable scan_plain_tiles(const std::filesystem::path& map_dir);

/// The generation named by MAP/HEAD, std::nullopt when the map has no HEAD (generation 0).
[[nodiscard]] std::optional<std::int64_t> read_head(const std::filesystem::path& map_dir);
/// Replaces MAP/HEAD atomically (temp file, fsync, rename, fsync of the folder).
void write_head(const std::filesystem::path& map_dir, std::int64_t generation);
[[nodiscard]] std::filesystem::path generation_manifest_path(const std::filesystem::path& map_dir,
                                                             std::int64_t generation);
/// Generation N (0: the plain tiles, unless pruned). Throws InputError naming the file when the manifest
/// is missing, malformed or names files that cannot be tiles of that generation.
[[nodiscard]] Generation read_generation(const std::filesystem::path& map_dir, std::int64_t generation);
/// Writes generations/<N>.yaml atomically.
void write_generation_manifest(const std::filesystem::path& map_dir, const Generation& g);
/// The oldest generation still complete (0 unless pruned).
[[nodiscard]] std::int64_t oldest_generation(const std::filesystem::path& map_dir);

/// The committed generations, oldest first (0 .. HEAD, minus pruned ones).
[[nodiscard]] std::vector<GenerationInfo> list_generations(const std::filesystem::path& map_dir);

/// Makes HEAD a new generation with the tiles of `target` (default: the parent of HEAD). Nothing is
/// deleted. Takes the writer lock. Returns the new generation.
std::int64_t rollback_map(const std::filesystem::path& map_dir, std::optional<std::int64_t> target,
                          bool wait_for_lock = false);

struct PruneStats {
  std::size_t generations_removed = 0;
  std::size_t files_removed = 0;
  std::uint64_t bytes_removed = 0;
};
/// Keeps the last `keep` committed generations (HEAD always), removes older manifests and every file of
/// tiles/ that no kept generation uses (orphans of uncommitted generations included). Takes the lock.
/// A reader that has an older generation open may lose its files.
PruneStats prune_map(const std::filesystem::path& map_dir, int keep, bool wait_for_lock = false);

/// Writes generation N of the map as a plain map folder (map.yaml, tiles/tile_<ix>_<iy>.png, mask/,
/// stationarity/) at `out`, which must not exist or be empty.
void checkout_map(const std::filesystem::path& map_dir, std::int64_t generation,
                  const std::filesystem::path& out);

/// Current UTC time, ISO 8601.
[[nodiscard]] std::string utc_now_iso8601();

}  // namespace perennial::map
