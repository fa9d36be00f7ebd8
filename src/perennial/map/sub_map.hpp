#pragma once
// The sub-map of the paper (section V): an earth-aligned rectangle of cells assembled from the tiles in
// memory, with its mask layer. Each cell is one byte: occupancy (0..100) in the low 7 bits, the fixed
// flag in bit 7, so the matcher reads both with one load. Cells of tiles that do not exist read unknown.
#include <cstdint>
#include <vector>

#include "perennial/map/tile_cache.hpp"

namespace perennial::map {

inline constexpr std::uint8_t kFixedBit = 0x80;

class SubMap {
 public:
  SubMap() = default;
  /// The rectangle of `width` x `height` cells whose south-west cell is `origin`.
  SubMap(const TileGrid& grid, CellIndex origin, int width, int height);
  /// Makes this the rectangle the constructor makes, all unknown, reusing the cells' storage.
  void reset(const TileGrid& grid, CellIndex origin, int width, int height);
  /// Room for `cells` cells, so that resets up to that size allocate nothing.
  void reserve(std::size_t cells) { cells_.reserve(cells); }

  /// Assembles the square sub-map that holds the disc of `radius` around `center` from the tiles in the
  /// cache (tiles not in the cache read as unknown: call TileCache::require_disc first).
  static SubMap assemble(const TileCache& cache, Vec2 center, double radius);
  /// Assembles an arbitrary cell rectangle.
  static SubMap assemble(const TileCache& cache, CellIndex origin, int width, int height);

  [[nodiscard]] CellIndex origin() const { return origin_; }
  [[nodiscard]] int width() const { return width_; }
  [[nodiscard]] int height() const { return height_; }
  [[nodiscard]] double resolution() const { return resolution_; }
  [[nodiscard]] double inverse_resolution() const { return inv_resolution_; }
  /// South-west corner of the rectangle in the map frame [m].
  [[nodiscard]] Vec2 origin_m() const {
    return {static_cast<double>(origin_.x) * resolution_, static_cast<double>(origin_.y) * resolution_};
  }

  [[nodiscard]] bool contains(std::int64_t ix, std::int64_t iy) const {
    return ix >= 0 && iy >= 0 && ix < width_ && iy < height_;
  }
  /// Cell code at sub-map coordinates (ix, iy) (no bounds check).
  [[nodiscard]] std::uint8_t code(std::int64_t ix, std::int64_t iy) const {
    return cells_[static_cast<std::size_t>(iy) * width_ + ix];
  }
  [[nodiscard]] std::uint8_t occupancy(std::int64_t ix, std::int64_t iy) const { return code(ix, iy) & 0x7F; }
  [[nodiscard]] bool fixed(std::int64_t ix, std::int64_t iy) const { return (code(ix, iy) & kFixedBit) != 0; }
  [[nodiscard]] const std::vector<std::uint8_t>& cells() const { return cells_; }
  [[nodiscard]] std::vector<std::uint8_t>& mutable_cells() { return cells_; }
  [[nodiscard]] std::size_t stride() const { return static_cast<std::size_t>(width_); }

  void set(std::int64_t ix, std::int64_t iy, std::uint8_t occupancy, bool is_fixed) {
    cells_[static_cast<std::size_t>(iy) * width_ + ix] =
        static_cast<std::uint8_t>(occupancy | (is_fixed ? kFixedBit : 0));
  }

 private:
  CellIndex origin_{};
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.1;
  double inv_resolution_ = 10.0;
  std::vector<std::uint8_t> cells_;
};

}  // namespace perennial::map
