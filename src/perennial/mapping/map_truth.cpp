#include "perennial/mapping/map_truth.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <optional>

#include "perennial/core/error.hpp"
#include "perennial/map/mask_evaluation.hpp"
#include "perennial/map/tile.hpp"

namespace perennial::mapping {
using map::CellIndex;
using map::TileKey;
namespace {

class CellReader {
 public:
  explicit CellReader(const map::TileStore& store) : store_(store) {}
  int value(CellIndex c) {
    const map::TileGrid& g = store_.grid();
    const TileKey k = g.tile_of(c);
    auto it = tiles_.find(k);
    if (it == tiles_.end()) it = tiles_.emplace(k, store_.load(k)).first;
    if (!it->second) return map::kUnknownValue;
    return it->second->occupancy[it->second->index(g.local_of(c))];
  }

 private:
  const map::TileStore& store_;
  std::map<TileKey, std::optional<map::Tile>> tiles_;
};

}  // namespace

MapTruthResult check_map_against_truth(const map::TileStore& store, const std::vector<Polygon>& fixed,
                                       const std::vector<Polygon>& structures,
                                       const std::vector<Polygon>& parked, const MapTruthOptions& options,
                                       const map::TileStore* reference) {
  MapTruthResult r;
  const map::TileGrid& grid = store.grid();
  const double res = grid.resolution();
  // Cells are compared by global index (each reader walks its own tiles): only the cell size must agree.
  if (reference != nullptr && reference->grid().resolution() != res)
    throw OptionsError(fmt::format("map truth: the reference map {} has {} m cells, the map {} m",
                                   reference->directory().string(), reference->grid().resolution(), res));
  CellReader cells(store);
  std::optional<CellReader> ref;
  if (reference != nullptr) ref.emplace(*reference);
  // Outline cells of the fixed structures (the same cells as the mask evaluation's truth).
  for (const CellIndex& c : map::outline_cells(grid, fixed)) {
    bool observed = false, near = false, observable = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int v = cells.value({c.x + dx, c.y + dy});
        observed = observed || v != map::kUnknownValue;
        near = near || v > options.occupied_above;
        if (ref) observable = observable || ref->value({c.x + dx, c.y + dy}) > options.occupied_above;
      }
    const bool hit = cells.value(c) > options.occupied_above;
    if (observable) {
      ++r.observable_cells;
      if (hit) ++r.observable_occupied;
      if (near) ++r.observable_occupied_near;
    }
    if (!observed) continue;
    ++r.structure_cells;
    if (hit) ++r.structure_occupied;
    if (near) ++r.structure_occupied_near;
  }
  // Every occupied cell of the map, classified.
  const map::FootprintSet all_structures(structures), vehicles(parked);
  const double tol = options.tolerance_m + 0.5 * std::sqrt(2.0) * res;  // from the cell centre
  for (const TileKey& k : store.list()) {
    const std::optional<map::Tile> tile = store.load(k);
    if (!tile) continue;
    const CellIndex first = grid.first_cell(k);
    for (int y = 0; y < tile->side; ++y)
      for (int x = 0; x < tile->side; ++x) {
        if (tile->occupancy[tile->index({x, y})] <= options.occupied_above) continue;
        ++r.occupied_cells;
        const Vec2 c = grid.cell_center({first.x + x, first.y + y});
        if (all_structures.near(c, tol))
          ++r.occupied_structure;
        else if (vehicles.near(c, tol))
          ++r.occupied_parked;
        else
          ++r.occupied_other;
      }
  }
  return r;
}

}  // namespace perennial::mapping
