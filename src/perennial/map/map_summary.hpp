#pragma once
// What a map folder holds (for `perennial map info`) and a mosaic image of it (`perennial map export`).
#include <cstdint>
#include <optional>

#include "perennial/io/png_image.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::map {

struct CellRect {
  CellIndex min{};  ///< inclusive
  CellIndex max{};  ///< inclusive
  [[nodiscard]] std::int64_t width() const { return max.x - min.x + 1; }
  [[nodiscard]] std::int64_t height() const { return max.y - min.y + 1; }
};

struct MapSummary {
  std::size_t tiles = 0;       ///< tiles with an occupancy file
  std::size_t mask_tiles = 0;  ///< tiles with a mask file
  std::optional<CellRect> extent;
  std::uint64_t cells_occupied = 0;  ///< value > 65 (ROS occupied_thresh)
  std::uint64_t cells_free = 0;      ///< value < 20 (ROS free_thresh)
  std::uint64_t cells_unknown = 0;   ///< everything else, including never observed
  std::uint64_t cells_fixed = 0;
  std::uint64_t bytes_on_disk = 0;
  std::uint64_t bytes_in_memory = 0;  ///< all tiles with their masks, as the cache holds them
};

/// Reads every tile (so a corrupt one is reported by name).
MapSummary summarize_map(const TileStore& store);

/// The rectangle in cells covering the metric region [min, max].
CellRect cell_rect_of_region(const TileGrid& grid, Vec2 min, Vec2 max);

struct MosaicOptions {
  bool mask_overlay = false;  ///< draw fixed cells in red over the occupancy (RGB output)
  int downsample = 1;         ///< one pixel per downsample x downsample cells (their mean)
};

/// North-up mosaic of the cells in `rect`; cells of absent tiles are unknown grey.
io::RgbImage render_mosaic(const TileStore& store, const CellRect& rect, const MosaicOptions& options = {});

}  // namespace perennial::map
