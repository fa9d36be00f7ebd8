#pragma once
// The world is a grid of square tiles, each a grid of square cells (paper section IV: 30 m tiles of
// 0.10 m cells). Integer keys with explicit conversions; no axis swaps: x = east, y = north everywhere.
// A global cell index is floor(coordinate / resolution); a tile key is floor(cell / cells_per_side).
#include <cmath>
#include <compare>
#include <cstdint>
#include <functional>
#include <vector>

#include "perennial/core/pose2.hpp"

namespace perennial::map {

struct TileGridOptions {
  double tile_size_m = 30.0;   ///< side of a tile [m] (paper: 30 m)
  double resolution_m = 0.10;  ///< side of a cell [m] (paper: 10 cm)

  /// Throws OptionsError unless both are positive and the tile holds a whole number of cells.
  void validate() const;
  [[nodiscard]] int cells_per_side() const { return static_cast<int>(std::lround(tile_size_m / resolution_m)); }
};

/// A tile's integer coordinates: tile (x, y) covers [x, x+1) * tile_size in each axis.
struct TileKey {
  std::int32_t x = 0;
  std::int32_t y = 0;
  auto operator<=>(const TileKey&) const = default;
};

/// A cell's global integer coordinates (any sign): cell (x, y) covers [x, x+1) * resolution.
struct CellIndex {
  std::int64_t x = 0;
  std::int64_t y = 0;
  auto operator<=>(const CellIndex&) const = default;
};

/// A cell's coordinates inside its tile, both in [0, cells_per_side).
struct LocalCell {
  int x = 0;
  int y = 0;
  auto operator<=>(const LocalCell&) const = default;
};

/// Floor division for negative numerators (C++ '/' truncates toward zero).
constexpr std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && ((a < 0) != (b < 0))) ? q - 1 : q;
}

class TileGrid {
 public:
  explicit TileGrid(TileGridOptions options = {});

  [[nodiscard]] const TileGridOptions& options() const { return options_; }
  [[nodiscard]] double resolution() const { return options_.resolution_m; }
  [[nodiscard]] double inverse_resolution() const { return inv_resolution_; }
  [[nodiscard]] int cells_per_side() const { return cells_per_side_; }

  [[nodiscard]] CellIndex cell_of(Vec2 p) const {
    return {static_cast<std::int64_t>(std::floor(p.x * inv_resolution_)),
            static_cast<std::int64_t>(std::floor(p.y * inv_resolution_))};
  }
  [[nodiscard]] Vec2 cell_center(CellIndex c) const {
    return {(static_cast<double>(c.x) + 0.5) * options_.resolution_m,
            (static_cast<double>(c.y) + 0.5) * options_.resolution_m};
  }
  [[nodiscard]] TileKey tile_of(CellIndex c) const {
    return {static_cast<std::int32_t>(floor_div(c.x, cells_per_side_)),
            static_cast<std::int32_t>(floor_div(c.y, cells_per_side_))};
  }
  [[nodiscard]] TileKey tile_of(Vec2 p) const { return tile_of(cell_of(p)); }
  [[nodiscard]] LocalCell local_of(CellIndex c) const {
    const TileKey t = tile_of(c);
    return {static_cast<int>(c.x - std::int64_t{t.x} * cells_per_side_),
            static_cast<int>(c.y - std::int64_t{t.y} * cells_per_side_)};
  }
  [[nodiscard]] CellIndex global_of(TileKey t, LocalCell l) const {
    return {std::int64_t{t.x} * cells_per_side_ + l.x, std::int64_t{t.y} * cells_per_side_ + l.y};
  }
  /// The tile's first cell (its south-west corner).
  [[nodiscard]] CellIndex first_cell(TileKey t) const { return global_of(t, {0, 0}); }
  /// The tile's south-west corner in metres.
  [[nodiscard]] Vec2 tile_origin(TileKey t) const {
    return {t.x * options_.tile_size_m, t.y * options_.tile_size_m};
  }
  /// Every tile that intersects the disc of `radius` metres around `center`, in row-major order.
  [[nodiscard]] std::vector<TileKey> tiles_in_disc(Vec2 center, double radius) const;

 private:
  TileGridOptions options_;
  int cells_per_side_;
  double inv_resolution_;
};

struct TileKeyHash {
  std::size_t operator()(const TileKey& k) const noexcept {
    return std::hash<std::uint64_t>{}((static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.x)) << 32) |
                                      static_cast<std::uint32_t>(k.y));
  }
};

}  // namespace perennial::map
