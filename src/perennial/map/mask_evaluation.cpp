#include "perennial/map/mask_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>

namespace perennial::map {
namespace {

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

/// Cell values of a map folder, tiles loaded once.
class Cells {
 public:
  explicit Cells(const TileStore& store) : store_(store) {}
  const Tile* tile(TileKey k) {
    auto it = tiles_.find(k);
    if (it == tiles_.end()) it = tiles_.emplace(k, store_.load(k)).first;
    return it->second ? &*it->second : nullptr;
  }
  int occupancy(CellIndex c) {
    const Tile* t = tile(store_.grid().tile_of(c));
    return t ? t->occupancy[t->index(store_.grid().local_of(c))] : kUnknownValue;
  }
  bool fixed(CellIndex c) {
    const Tile* t = tile(store_.grid().tile_of(c));
    return t != nullptr && t->is_fixed(store_.grid().local_of(c));
  }

 private:
  const TileStore& store_;
  std::map<TileKey, std::optional<Tile>> tiles_;
};

}  // namespace

std::set<CellIndex> outline_cells(const TileGrid& grid, const std::vector<Polygon>& polygons) {
  const double res = grid.resolution();
  std::set<CellIndex> outline;
  for (const Polygon& p : polygons)
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Vec2 a = p[i], b = p[(i + 1) % p.size()];
      const int n = std::max(1, static_cast<int>(std::ceil(std::hypot(b.x - a.x, b.y - a.y) / (0.25 * res))));
      for (int k = 0; k <= n; ++k) {
        const double u = static_cast<double>(k) / n;
        outline.insert(grid.cell_of({a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)}));
      }
    }
  return outline;
}

FootprintSet::FootprintSet(const std::vector<Polygon>& polygons) : polygons_(polygons) {
  for (const Polygon& p : polygons) {
    Box b{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (const Vec2& v : p) {
      b.x0 = std::min(b.x0, v.x);
      b.y0 = std::min(b.y0, v.y);
      b.x1 = std::max(b.x1, v.x);
      b.y1 = std::max(b.y1, v.y);
    }
    boxes_.push_back(b);
  }
}

bool FootprintSet::near(Vec2 p, double tolerance) const {
  for (std::size_t i = 0; i < polygons_.size(); ++i) {
    const Box& b = boxes_[i];
    if (p.x < b.x0 - tolerance || p.x > b.x1 + tolerance || p.y < b.y0 - tolerance || p.y > b.y1 + tolerance)
      continue;
    if (distance_to(polygons_[i], p) <= tolerance) return true;
  }
  return false;
}

MaskEvaluation evaluate_mask(const TileStore& store, const std::vector<Polygon>& fixed,
                             const std::vector<Polygon>& other_static, const MaskEvaluationOptions& options) {
  MaskEvaluation r;
  const TileGrid& grid = store.grid();
  const double res = grid.resolution();
  Cells cells(store);
  for (const CellIndex& c : outline_cells(grid, fixed)) {
    bool observed = false, near = false;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const CellIndex n{c.x + dx, c.y + dy};
        observed = observed || cells.occupancy(n) != kUnknownValue;
        near = near || cells.fixed(n);
      }
    if (!observed) continue;
    ++r.truth_cells;
    if (cells.fixed(c)) ++r.truth_found;
    if (near) ++r.truth_found_near;
  }
  // Every fixed cell of the mask, classified.
  const FootprintSet fixed_fp(fixed), static_fp(other_static);
  const double tol = options.tolerance_m + 0.5 * std::sqrt(2.0) * res;  // from the cell centre
  for (const TileKey& k : store.list()) {
    const Tile* t = cells.tile(k);
    if (t == nullptr || !t->has_mask()) continue;
    const CellIndex first = grid.first_cell(k);
    for (int y = 0; y < t->side; ++y)
      for (int x = 0; x < t->side; ++x) {
        if (!t->is_fixed({x, y})) continue;
        ++r.mask_cells;
        const Vec2 c = grid.cell_center({first.x + x, first.y + y});
        if (fixed_fp.near(c, tol))
          ++r.mask_on_fixed;
        else if (static_fp.near(c, tol))
          ++r.mask_on_static;
        else
          ++r.mask_elsewhere;
      }
  }
  return r;
}

std::vector<Polygon> mask_shape_polygons(const std::vector<MaskShape>& shapes) {
  std::vector<Polygon> out;
  for (const MaskShape& s : shapes) {
    if (s.rings.empty() || s.rings.front().empty()) continue;
    switch (s.kind) {
      case MaskShape::Kind::kPolygon:
        out.push_back(s.rings.front());
        break;
      case MaskShape::Kind::kDisc: {
        Polygon p;
        const Vec2 c = s.rings.front().front();
        for (int k = 0; k < 16; ++k) {
          const double a = 2.0 * std::numbers::pi * k / 16.0;
          p.push_back({c.x + s.size_m * std::cos(a), c.y + s.size_m * std::sin(a)});
        }
        out.push_back(std::move(p));
        break;
      }
      case MaskShape::Kind::kBand: {
        const Polygon& line = s.rings.front();
        for (std::size_t i = 0; i + 1 < line.size(); ++i) {
          const Vec2 a = line[i], b = line[i + 1];
          const double len = std::hypot(b.x - a.x, b.y - a.y);
          if (len <= 0.0) continue;
          const double nx = -(b.y - a.y) / len * 0.5 * s.size_m, ny = (b.x - a.x) / len * 0.5 * s.size_m;
          out.push_back(
              {{a.x + nx, a.y + ny}, {a.x - nx, a.y - ny}, {b.x - nx, b.y - ny}, {b.x + nx, b.y + ny}});
        }
        break;
      }
    }
  }
  return out;
}

}  // namespace perennial::map
