#pragma once
// One map tile in memory: the occupancy layer (0..100, 50 = never observed) and, where the map has one,
// the fixed-structure mask layer (1 = fixed: buildings, trunks, posts, lights; never updated).
#include <cstdint>
#include <vector>

#include "perennial/map/tile_grid.hpp"

namespace perennial::map {

inline constexpr std::uint8_t kFreeValue = 0;
inline constexpr std::uint8_t kUnknownValue = 50;
inline constexpr std::uint8_t kOccupiedValue = 100;

struct Tile {
  TileKey key{};
  int side = 0;                       ///< cells per side
  std::vector<std::uint8_t> occupancy;  ///< side*side, row-major: index = y * side + x, y growing north
  std::vector<std::uint8_t> fixed;      ///< empty (no mask) or side*side of 0/1

  /// A tile never observed: every cell unknown, no mask.
  static Tile unknown(TileKey key, int side) {
    return Tile{key, side, std::vector<std::uint8_t>(static_cast<std::size_t>(side) * side, kUnknownValue), {}};
  }
  [[nodiscard]] std::size_t index(LocalCell c) const { return static_cast<std::size_t>(c.y) * side + c.x; }
  [[nodiscard]] bool has_mask() const { return !fixed.empty(); }
  [[nodiscard]] bool is_fixed(LocalCell c) const { return has_mask() && fixed[index(c)] != 0; }
  [[nodiscard]] std::size_t memory_bytes() const { return occupancy.capacity() + fixed.capacity() + sizeof(Tile); }
  /// Gives the tile a mask layer (all cells not fixed) if it has none.
  void ensure_mask() {
    if (fixed.empty()) fixed.assign(occupancy.size(), 0);
  }
};

}  // namespace perennial::map
