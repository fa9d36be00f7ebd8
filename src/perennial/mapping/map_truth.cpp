#include "perennial/mapping/map_truth.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "perennial/core/error.hpp"
#include "perennial/map/tile.hpp"

namespace perennial::mapping {
using map::CellIndex;
using map::TileKey;
namespace {

struct Box {
  double x0, y0, x1, y1;
};
Box box_of(const Polygon& p) {
  Box b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Vec2& v : p) {
    b.x0 = std::min(b.x0, v.x);
    b.y0 = std::min(b.y0, v.y);
    b.x1 = std::max(b.x1, v.x);
    b.y1 = std::max(b.y1, v.y);
  }
  return b;
}

bool inside(const Polygon& poly, Vec2 p) {  // even-odd rule
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 a = poly[i], b = poly[j];
    if ((a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

double distance_to(const Polygon& poly, Vec2 p) {
  if (poly.size() >= 3 && inside(poly, p)) return 0.0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
    const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
    const double u = l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, std::hypot(p.x - (a.x + u * dx), p.y - (a.y + u * dy)));
  }
  return best;
}

class Footprints {
 public:
  explicit Footprints(const std::vector<Polygon>& polys) : polys_(polys) {
    for (const Polygon& p : polys) boxes_.push_back(box_of(p));
  }
  [[nodiscard]] bool near(Vec2 p, double tol) const {
    for (std::size_t i = 0; i < polys_.size(); ++i) {
      const Box& b = boxes_[i];
      if (p.x < b.x0 - tol || p.x > b.x1 + tol || p.y < b.y0 - tol || p.y > b.y1 + tol) continue;
      if (distance_to(polys_[i], p) <= tol) return true;
    }
    return false;
  }

 private:
  const std::vector<Polygon>& polys_;
  std::vector<Box> boxes_;
};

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
  // Outline cells of the fixed structures: the ring sampled at a quarter cell.
  std::set<CellIndex> outline;
  for (const Polygon& p : fixed)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 a = p[i], b = p[(i + 1) % p.size()];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      const int n = std::max(1, static_cast<int>(std::ceil(len / (0.25 * res))));
      for (int k = 0; k <= n; ++k) {
        const double u = static_cast<double>(k) / n;
        outline.insert(grid.cell_of({a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)}));
      }
    }
  for (const CellIndex& c : outline) {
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
  const Footprints all_structures(structures), vehicles(parked);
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
