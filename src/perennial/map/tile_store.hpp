#pragma once
// A map folder on disk: map.yaml, tiles/tile_<ix>_<iy>.png (occupancy) and mask/mask_<ix>_<iy>.png
// (fixed structures). Every write is atomic; a corrupt, truncated or wrong-size tile is an error naming
// the file and is never replaced by a blank tile.
#include <filesystem>
#include <optional>
#include <vector>

#include "perennial/map/map_metadata.hpp"
#include "perennial/map/tile.hpp"

namespace perennial::map {

class TileStore {
 public:
  /// Creates MAP (and its sub-folders) with a new map.yaml. Throws OptionsError if MAP already holds a
  /// map with another geometry (an existing map of the same geometry is reused as it is).
  static TileStore create(const std::filesystem::path& dir, const MapMetadata& metadata);
  /// Opens an existing map folder. Throws InputError when map.yaml is missing or wrong.
  static TileStore open(const std::filesystem::path& dir);

  [[nodiscard]] const std::filesystem::path& directory() const { return dir_; }
  [[nodiscard]] const MapMetadata& metadata() const { return metadata_; }
  [[nodiscard]] const TileGrid& grid() const { return grid_; }

  /// The tile, with its mask layer when a mask file exists; std::nullopt when neither file exists.
  [[nodiscard]] std::optional<Tile> load(TileKey key) const;
  /// Writes the occupancy layer and, if the tile has one, the mask layer (each atomically).
  void save(const Tile& tile) const;
  /// Writes only the occupancy layer (the tile cache: a drive changes occupancy, never the mask).
  void save_occupancy(const Tile& tile) const;
  /// Writes only the mask layer (e.g. rasterised from GeoJSON), leaving the occupancy file as it is.
  void save_mask(const Tile& tile) const;

  /// Keys of all tiles with an occupancy or a mask file, sorted.
  [[nodiscard]] std::vector<TileKey> list() const;
  [[nodiscard]] std::filesystem::path occupancy_path(TileKey key) const;
  [[nodiscard]] std::filesystem::path mask_path(TileKey key) const;

 private:
  TileStore(std::filesystem::path dir, MapMetadata metadata);
  std::filesystem::path dir_;
  MapMetadata metadata_;
  TileGrid grid_;
};

}  // namespace perennial::map
