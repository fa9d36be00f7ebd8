#pragma once
// The map frame of one scan and the map update (paper section V-A, eq. 2).
//
// The map frame encloses the occupancy vector: cells holding a measurement are occupied (100), cells
// crossed by the ray from the sensor to a measurement are free (0), the rest unknown. A cell both hit and
// crossed in the same scan counts as hit. The frame is laid on the tiles' own cell lattice (earth-aligned,
// not car-aligned as drawn in the paper), so projecting it onto the tiles is exact: no resampling, no holes,
// no double counting, and each tile cell changes at most once per scan. Eq. 2 then moves every tile cell
// under a free frame cell down by delta and under a hit frame cell up by delta, clamped to 0..100; cells
// of the fixed mask never change when the mask is respected.
#include <cstdint>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/tile_cache.hpp"

namespace perennial::map {

enum class FrameCell : std::uint8_t { kUnknown = 0, kFree = 1, kHit = 2 };

struct MapFrame {
  CellIndex origin{};  ///< global index of the frame's south-west cell
  int width = 0;
  int height = 0;
  std::vector<FrameCell> cells;  ///< row-major, y growing north
  std::size_t rays = 0;

  [[nodiscard]] FrameCell at(int x, int y) const { return cells[static_cast<std::size_t>(y) * width + x]; }
  [[nodiscard]] std::size_t count(FrameCell state) const;
};

struct MapUpdateOptions {
  int delta = 6;             ///< delta_updt of eq. 2 (paper: 6, with an update every 5 m)
  bool respect_mask = true;  ///< cells of the fixed mask are never updated (paper section V-B)
};

struct MapUpdateStats {
  std::size_t rays = 0;
  std::size_t hit_cells = 0;      ///< frame cells marked occupied
  std::size_t free_cells = 0;     ///< frame cells marked free
  std::size_t changed_cells = 0;  ///< tile cells whose value moved
  std::size_t masked_cells = 0;   ///< tile cells left alone because they are fixed
};

struct MapFrameOptions {
  /// Cells this close to the hit are not freed by its ray: a ray grazing a wall crosses the wall's own
  /// cells just before its hit, and freeing them would erase walls seen at a shallow angle [m].
  double free_margin_m = 0.15;
  /// Cells within this many cells (8-neighbourhood rings) of a hit of the same scan are not freed either.
  /// Why: a ray grazing a surface crosses the cells just in front of it far from its own hit (the margin
  /// above does not reach them), so over many scans the near side of every surface is eroded and the
  /// occupied band sits behind the true surface, as seen from where the car drove; a scan matched on such a
  /// map lands a few centimetres off (docs/tuning.md). 0 disables it.
  int hit_guard_cells = 2;
};

/// Builds the map frame of an occupancy vector seen from the car pose T_map_car. Rays free cells from where
/// the beam enters the height band (OccupancyVector::free_from) to free_margin_m before the hit.
MapFrame build_map_frame(const TileGrid& grid, const OccupancyVector& scan, const Pose2& T_map_car,
                         const MapFrameOptions& options = {});
/// The same into `frame`, whose cells' storage is reused: a caller projecting every scan allocates
/// nothing once it has seen its largest frame (a frame made and freed at every scan cut the heap into
/// holes; docs/map-generations.md, "Memory of a drive").
void build_map_frame(const TileGrid& grid, const OccupancyVector& scan, const Pose2& T_map_car,
                     const MapFrameOptions& options, MapFrame& frame);

/// Applies eq. 2 to the tiles under the frame (loading them through the cache and marking them dirty).
MapUpdateStats apply_map_frame(TileCache& cache, const MapFrame& frame, const MapUpdateOptions& options = {});

/// Eq. 2 for one cell.
constexpr std::uint8_t update_cell(std::uint8_t v_tile, FrameCell v_frame, int delta) {
  if (v_frame == FrameCell::kFree) return static_cast<std::uint8_t>(v_tile > delta ? v_tile - delta : 0);
  if (v_frame == FrameCell::kHit)
    return static_cast<std::uint8_t>(v_tile + delta < 100 ? v_tile + delta : 100);
  return v_tile;
}

}  // namespace perennial::map
