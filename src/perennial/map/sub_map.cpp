#include "perennial/map/sub_map.hpp"

#include <algorithm>
#include <cmath>

namespace perennial::map {

SubMap::SubMap(const TileGrid& grid, CellIndex origin, int width, int height)
    : origin_(origin),
      width_(width),
      height_(height),
      resolution_(grid.resolution()),
      inv_resolution_(grid.inverse_resolution()),
      cells_(static_cast<std::size_t>(width) * height, kUnknownValue) {}

void SubMap::reset(const TileGrid& grid, CellIndex origin, int width, int height) {
  origin_ = origin;
  width_ = width;
  height_ = height;
  resolution_ = grid.resolution();
  inv_resolution_ = grid.inverse_resolution();
  cells_.assign(static_cast<std::size_t>(width) * height, kUnknownValue);
}

SubMap SubMap::assemble(const TileCache& cache, Vec2 center, double radius) {
  const TileGrid& grid = cache.grid();
  const CellIndex lo = grid.cell_of({center.x - radius, center.y - radius});
  const CellIndex hi = grid.cell_of({center.x + radius, center.y + radius});
  return assemble(cache, lo, static_cast<int>(hi.x - lo.x + 1), static_cast<int>(hi.y - lo.y + 1));
}

SubMap SubMap::assemble(const TileCache& cache, CellIndex origin, int width, int height) {
  const TileGrid& grid = cache.grid();
  SubMap sub(grid, origin, width, height);
  const int n = grid.cells_per_side();
  const CellIndex last{origin.x + width - 1, origin.y + height - 1};
  const TileKey t0 = grid.tile_of(origin);
  const TileKey t1 = grid.tile_of(last);
  // Copy tile by tile: each tile contributes one rectangle of rows.
  for (std::int32_t ty = t0.y; ty <= t1.y; ++ty) {
    for (std::int32_t tx = t0.x; tx <= t1.x; ++tx) {
      const Tile* tile = cache.find({tx, ty});
      if (tile == nullptr) continue;  // unknown
      const CellIndex first = grid.first_cell({tx, ty});
      const std::int64_t x0 = std::max(first.x, origin.x), x1 = std::min(first.x + n - 1, last.x);
      const std::int64_t y0 = std::max(first.y, origin.y), y1 = std::min(first.y + n - 1, last.y);
      for (std::int64_t gy = y0; gy <= y1; ++gy) {
        const std::size_t src =
            static_cast<std::size_t>(gy - first.y) * n + static_cast<std::size_t>(x0 - first.x);
        std::uint8_t* dst = &sub.cells_[static_cast<std::size_t>(gy - origin.y) * width + (x0 - origin.x)];
        const std::size_t count = static_cast<std::size_t>(x1 - x0 + 1);
        const std::uint8_t* __restrict occ = tile->occupancy.data() + src;
        std::uint8_t* __restrict out = dst;
        if (tile->has_mask()) {
          // One pass, branch-free (the compiler vectorizes it): the occupancy byte and the fixed bit.
          const std::uint8_t* __restrict fixed = tile->fixed.data() + src;
          for (std::size_t i = 0; i < count; ++i)
            out[i] = static_cast<std::uint8_t>(occ[i] | (fixed[i] != 0 ? kFixedBit : 0));
        } else {
          std::copy_n(occ, count, out);
        }
      }
    }
  }
  return sub;
}

}  // namespace perennial::map
