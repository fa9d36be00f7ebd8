#include "perennial/map/map_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace perennial::map {

std::size_t MapFrame::count(FrameCell state) const {
  return static_cast<std::size_t>(std::count(cells.begin(), cells.end(), state));
}

namespace {

// A frame cell's state while the rays are traced: guarded (MapFrameOptions::hit_guard_cells) and neither
// hit nor free; back to unknown once every ray is traced. One byte test then decides "may a ray free it".
constexpr auto kGuarded = static_cast<FrameCell>(3);
static_assert(static_cast<int>(FrameCell::kUnknown) == 0,
              "apply_map_frame skips unknown cells as zero bytes");

/// Marks free every cell the segment a -> b crosses before the cell holding b (Amanatides & Woo traversal,
/// so no crossed cell is skipped, unlike Bresenham on a corner); hit and guarded cells stay as they are.
/// Coordinates in cells relative to the frame.
void trace_free(MapFrame& f, double ax, double ay, double bx, double by) {
  auto ix = static_cast<std::int64_t>(std::floor(ax)), iy = static_cast<std::int64_t>(std::floor(ay));
  const auto ex = static_cast<std::int64_t>(std::floor(bx)), ey = static_cast<std::int64_t>(std::floor(by));
  const double dx = bx - ax, dy = by - ay;
  const int step_x = dx > 0 ? 1 : (dx < 0 ? -1 : 0), step_y = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double t_dx = step_x != 0 ? std::abs(1.0 / dx) : kInf, t_dy = step_y != 0 ? std::abs(1.0 / dy) : kInf;
  double t_x = step_x > 0 ? (static_cast<double>(ix) + 1.0 - ax) * t_dx
                          : (step_x < 0 ? (ax - static_cast<double>(ix)) * t_dx : kInf);
  double t_y = step_y > 0 ? (static_cast<double>(iy) + 1.0 - ay) * t_dy
                          : (step_y < 0 ? (ay - static_cast<double>(iy)) * t_dy : kInf);
  FrameCell* cells = f.cells.data();
  const auto width = static_cast<std::uint64_t>(f.width), height = static_cast<std::uint64_t>(f.height);
  // At most |ex - ix| + |ey - iy| steps: bounds the loop whatever the rounding.
  std::int64_t steps = std::abs(ex - ix) + std::abs(ey - iy);
  while (steps-- >= 0 && !(ix == ex && iy == ey)) {
    // One unsigned comparison per axis (a negative index wraps far above the size).
    if (static_cast<std::uint64_t>(ix) < width && static_cast<std::uint64_t>(iy) < height) {
      FrameCell& c = cells[static_cast<std::uint64_t>(iy) * width + static_cast<std::uint64_t>(ix)];
      if (c == FrameCell::kUnknown) c = FrameCell::kFree;  // not hit, not guarded, not free already
    }
    if (t_x < t_y) {
      t_x += t_dx;
      ix += step_x;
    } else {
      t_y += t_dy;
      iy += step_y;
    }
  }
}

}  // namespace

MapFrame build_map_frame(const TileGrid& grid, const OccupancyVector& scan, const Pose2& T_map_car,
                         const MapFrameOptions& options) {
  MapFrame f;
  build_map_frame(grid, scan, T_map_car, options, f);
  return f;
}

void build_map_frame(const TileGrid& grid, const OccupancyVector& scan, const Pose2& T_map_car,
                     const MapFrameOptions& options, MapFrame& f) {
  // The hits in the map frame, per thread, reused from scan to scan (as f's cells are: see the header).
  thread_local std::vector<Vec2> hits;
  thread_local std::vector<float> from;
  hits.clear();
  from.clear();
  const Vec2 sensor = T_map_car.apply(scan.sensor_origin_car);
  hits.reserve(scan.points.size());
  const bool has_from = scan.free_from.size() == scan.points.size();
  double min_x = sensor.x, max_x = sensor.x, min_y = sensor.y, max_y = sensor.y;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point2f& p = scan.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    const Vec2 w = T_map_car.apply({p.x, p.y});
    hits.push_back(w);
    from.push_back(has_from ? scan.free_from[i] : 0.0f);
    min_x = std::min(min_x, w.x);
    max_x = std::max(max_x, w.x);
    min_y = std::min(min_y, w.y);
    max_y = std::max(max_y, w.y);
  }
  const CellIndex lo = grid.cell_of({min_x, min_y});
  const CellIndex hi = grid.cell_of({max_x, max_y});
  f.origin = lo;
  f.width = static_cast<int>(hi.x - lo.x + 1);
  f.height = static_cast<int>(hi.y - lo.y + 1);
  f.cells.assign(static_cast<std::size_t>(f.width) * f.height, FrameCell::kUnknown);
  f.rays = hits.size();
  const double inv = grid.inverse_resolution();
  // Hits first, so that a later ray crossing a hit cell leaves it occupied.
  for (const Vec2& w : hits) {
    const CellIndex c = grid.cell_of(w);
    f.cells[static_cast<std::size_t>(c.y - lo.y) * f.width + (c.x - lo.x)] = FrameCell::kHit;
  }
  // The guard band around the hits (MapFrameOptions::hit_guard_cells): no ray of this scan frees it.
  const int g = options.hit_guard_cells;
  if (g > 0)
    for (const Vec2& w : hits) {
      const CellIndex c = grid.cell_of(w);
      const int x = static_cast<int>(c.x - lo.x), y = static_cast<int>(c.y - lo.y);
      for (int v = std::max(0, y - g); v <= std::min(f.height - 1, y + g); ++v) {
        FrameCell* row = f.cells.data() + static_cast<std::size_t>(v) * f.width;
        for (int u = std::max(0, x - g); u <= std::min(f.width - 1, x + g); ++u)
          if (row[u] == FrameCell::kUnknown) row[u] = kGuarded;
      }
    }
  const double sx = sensor.x * inv - static_cast<double>(lo.x),
               sy = sensor.y * inv - static_cast<double>(lo.y);
  const double margin_cells = options.free_margin_m * inv;
  for (std::size_t i = 0; i < hits.size(); ++i) {
    const double hx = hits[i].x * inv - static_cast<double>(lo.x),
                 hy = hits[i].y * inv - static_cast<double>(lo.y);
    const double dx = hx - sx, dy = hy - sy, len = std::hypot(dx, dy);
    const double start = static_cast<double>(from[i]) * len, end = len - margin_cells;
    if (end <= start || len <= 0.0) continue;
    const double ux = dx / len, uy = dy / len;
    trace_free(f, sx + ux * start, sy + uy * start, sx + ux * end, sy + uy * end);
  }
  if (g > 0) std::replace(f.cells.begin(), f.cells.end(), kGuarded, FrameCell::kUnknown);
}

MapUpdateStats apply_map_frame(TileCache& cache, const MapFrame& frame, const MapUpdateOptions& options) {
  MapUpdateStats stats;
  stats.rays = frame.rays;
  if (frame.width <= 0 || frame.height <= 0) return stats;
  const TileGrid& grid = cache.grid();
  const int n = grid.cells_per_side();
  const CellIndex last{frame.origin.x + frame.width - 1, frame.origin.y + frame.height - 1};
  const TileKey t0 = grid.tile_of(frame.origin), t1 = grid.tile_of(last);
  for (std::int32_t ty = t0.y; ty <= t1.y; ++ty) {
    for (std::int32_t tx = t0.x; tx <= t1.x; ++tx) {
      const CellIndex first = grid.first_cell({tx, ty});
      const std::int64_t x0 = std::max(first.x, frame.origin.x), x1 = std::min(first.x + n - 1, last.x);
      const std::int64_t y0 = std::max(first.y, frame.origin.y), y1 = std::min(first.y + n - 1, last.y);
      Tile* tile = nullptr;
      const std::uint8_t* fixed = nullptr;  // the tile's mask when it is respected
      std::uint8_t* occupancy = nullptr;
      bool changed = false;
      const auto w = static_cast<std::size_t>(x1 - x0 + 1);
      for (std::int64_t gy = y0; gy <= y1; ++gy) {
        const FrameCell* row = frame.cells.data() +
                               static_cast<std::size_t>(gy - frame.origin.y) * frame.width +
                               static_cast<std::size_t>(x0 - frame.origin.x);
        const std::size_t row_start =
            static_cast<std::size_t>(gy - first.y) * n + static_cast<std::size_t>(x0 - first.x);
        for (std::size_t u = 0; u < w; ++u) {
          // Most of a frame is unknown (outside the rays' fan): skipped eight cells per test.
          while (u + 8 <= w) {
            std::uint64_t eight = 0;
            std::memcpy(&eight, row + u, sizeof eight);
            if (eight != 0) break;
            u += 8;
          }
          if (u >= w) break;
          const FrameCell v = row[u];
          if (v == FrameCell::kUnknown) continue;
          (v == FrameCell::kHit ? stats.hit_cells : stats.free_cells)++;
          if (tile == nullptr) {  // only tiles the frame observes are touched
            tile = &cache.require({tx, ty});
            occupancy = tile->occupancy.data();
            if (options.respect_mask && tile->has_mask()) fixed = tile->fixed.data();
          }
          const std::size_t i = row_start + u;
          if (fixed != nullptr && fixed[i] != 0) {
            ++stats.masked_cells;
            continue;
          }
          const std::uint8_t updated = update_cell(occupancy[i], v, options.delta);
          if (updated != occupancy[i]) {
            occupancy[i] = updated;
            ++stats.changed_cells;
            changed = true;
          }
        }
      }
      if (changed) cache.mark_dirty({tx, ty});
    }
  }
  return stats;
}

}  // namespace perennial::map
