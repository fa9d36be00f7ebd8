#include "perennial/map/tile_grid.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "perennial/core/error.hpp"

namespace perennial::map {

void TileGridOptions::validate() const {
  if (!(tile_size_m > 0.0) || !(resolution_m > 0.0) || !std::isfinite(tile_size_m) ||
      !std::isfinite(resolution_m))
    throw OptionsError(
        fmt::format("tile size ({} m) and resolution ({} m) must be positive", tile_size_m, resolution_m));
  const double n = tile_size_m / resolution_m;
  // At most 4096 cells a side (16.8 million a tile, 16 MB a layer): a map.yaml asking for more would make
  // every tile loaded a multi-gigabyte allocation (the paper's tiles are 300 cells a side).
  if (std::abs(n - std::round(n)) > 1e-6 || n < 1.0 || n > 4096.0)
    throw OptionsError(fmt::format("tile size {} m is not a whole number of {} m cells (1..4096)",
                                   tile_size_m, resolution_m));
}

TileGrid::TileGrid(TileGridOptions options) : options_(options) {
  options_.validate();
  cells_per_side_ = options_.cells_per_side();
  inv_resolution_ = 1.0 / options_.resolution_m;
}

std::vector<TileKey> TileGrid::tiles_in_disc(Vec2 center, double radius) const {
  const TileKey lo = tile_of(Vec2{center.x - radius, center.y - radius});
  const TileKey hi = tile_of(Vec2{center.x + radius, center.y + radius});
  std::vector<TileKey> keys;
  for (std::int32_t ty = lo.y; ty <= hi.y; ++ty) {
    for (std::int32_t tx = lo.x; tx <= hi.x; ++tx) {
      // Distance from the centre to the tile's rectangle decides whether the disc touches it.
      const Vec2 o = tile_origin({tx, ty});
      const double dx = std::max({o.x - center.x, 0.0, center.x - (o.x + options_.tile_size_m)});
      const double dy = std::max({o.y - center.y, 0.0, center.y - (o.y + options_.tile_size_m)});
      if (dx * dx + dy * dy <= radius * radius) keys.push_back({tx, ty});
    }
  }
  return keys;
}

}  // namespace perennial::map
