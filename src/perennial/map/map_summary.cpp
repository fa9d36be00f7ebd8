#include "perennial/map/map_summary.hpp"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "perennial/map/tile_codec.hpp"

namespace perennial::map {

MapSummary summarize_map(const TileStore& store) {
  MapSummary s;
  const TileGrid& grid = store.grid();
  const int n = grid.cells_per_side();
  for (const TileKey key : store.list()) {
    const auto occ_path = store.occupancy_path(key), mask_path = store.mask_path(key);
    if (store.has_occupancy(key)) {
      ++s.tiles;
      if (!store.in_database()) s.bytes_on_disk += std::filesystem::file_size(occ_path);
    }
    if (store.has_mask(key)) {
      ++s.mask_tiles;
      if (!store.in_database()) s.bytes_on_disk += std::filesystem::file_size(mask_path);
    }
    const Tile tile = *store.load(key);
    s.bytes_in_memory += tile.memory_bytes();
    for (std::size_t i = 0; i < tile.occupancy.size(); ++i) {
      const std::uint8_t v = tile.occupancy[i];
      (v > 65 ? s.cells_occupied : (v < 20 ? s.cells_free : s.cells_unknown))++;
      if (tile.has_mask() && tile.fixed[i]) ++s.cells_fixed;
    }
    const CellIndex lo = grid.first_cell(key), hi{lo.x + n - 1, lo.y + n - 1};
    if (!s.extent) {
      s.extent = CellRect{lo, hi};
    } else {
      s.extent->min = {std::min(s.extent->min.x, lo.x), std::min(s.extent->min.y, lo.y)};
      s.extent->max = {std::max(s.extent->max.x, hi.x), std::max(s.extent->max.y, hi.y)};
    }
  }
  return s;
}

CellRect cell_rect_of_region(const TileGrid& grid, Vec2 min, Vec2 max) {
  if (!(max.x > min.x) || !(max.y > min.y)) throw std::invalid_argument("region: max must exceed min");
  const CellIndex lo = grid.cell_of(min);
  const CellIndex hi = grid.cell_of({max.x - 1e-9, max.y - 1e-9});
  return {lo, hi};
}

io::RgbImage render_mosaic(const TileStore& store, const CellRect& rect, const MosaicOptions& options) {
  const int ds = std::max(1, options.downsample);
  const TileGrid& grid = store.grid();
  const int n = grid.cells_per_side();
  const std::int64_t w_cells = rect.width(), h_cells = rect.height();
  if (w_cells <= 0 || h_cells <= 0 || w_cells > 400'000'000 || h_cells > 400'000'000 ||
      w_cells * h_cells > 400'000'000)
    throw std::invalid_argument(
        "mosaic: region is empty or larger than 400 million cells (use downsampling)");
  const int w = static_cast<int>((w_cells + ds - 1) / ds), h = static_cast<int>((h_cells + ds - 1) / ds);
  // Accumulate per output pixel: sum of occupancy, count, fixed count.
  std::vector<std::uint32_t> sum(static_cast<std::size_t>(w) * h, 0), count(sum.size(), 0),
      fixed(sum.size(), 0);
  const TileKey t0 = grid.tile_of(rect.min), t1 = grid.tile_of(rect.max);
  for (std::int32_t ty = t0.y; ty <= t1.y; ++ty)
    for (std::int32_t tx = t0.x; tx <= t1.x; ++tx) {
      const auto tile = store.load({tx, ty});
      if (!tile) continue;
      const CellIndex first = grid.first_cell({tx, ty});
      const std::int64_t x0 = std::max(first.x, rect.min.x), x1 = std::min(first.x + n - 1, rect.max.x);
      const std::int64_t y0 = std::max(first.y, rect.min.y), y1 = std::min(first.y + n - 1, rect.max.y);
      for (std::int64_t gy = y0; gy <= y1; ++gy)
        for (std::int64_t gx = x0; gx <= x1; ++gx) {
          const std::size_t src =
              static_cast<std::size_t>(gy - first.y) * n + static_cast<std::size_t>(gx - first.x);
          const auto px = static_cast<std::size_t>((gx - rect.min.x) / ds);
          const auto row = static_cast<std::size_t>((rect.max.y - gy) / ds);  // north up
          const std::size_t o = row * w + px;
          sum[o] += tile->occupancy[src];
          ++count[o];
          if (tile->has_mask() && tile->fixed[src]) ++fixed[o];
        }
    }
  io::RgbImage img{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w) * h * 3)};
  const std::uint32_t cells_per_pixel = static_cast<std::uint32_t>(ds * ds);
  for (std::size_t o = 0; o < sum.size(); ++o) {
    // Cells of absent tiles count as unknown (50) in the mean.
    const std::uint32_t total =
        sum[o] + (cells_per_pixel - std::min(count[o], cells_per_pixel)) * kUnknownValue;
    const auto v = static_cast<std::uint8_t>((total + cells_per_pixel / 2) / cells_per_pixel);
    const std::uint8_t g = occupancy_to_pixel(v);
    std::uint8_t* p = &img.pixels[o * 3];
    if (options.mask_overlay && fixed[o] * 2 >= cells_per_pixel) {
      p[0] = 220;
      p[1] = static_cast<std::uint8_t>(g / 4);
      p[2] = static_cast<std::uint8_t>(g / 4);
    } else {
      p[0] = p[1] = p[2] = g;
    }
  }
  return img;
}

}  // namespace perennial::map
