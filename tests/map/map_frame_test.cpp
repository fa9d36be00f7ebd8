#include "perennial/map/map_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <random>

#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

OccupancyVector scan_of(std::vector<Point2f> points) {
  OccupancyVector s;
  s.points = std::move(points);
  s.sensor_origin_car = {0.05, 0.05};
  return s;
}

std::uint8_t value_at(TileCache& cache, Vec2 p) {
  const CellIndex c = cache.grid().cell_of(p);
  const Tile& t = cache.require(cache.grid().tile_of(c));
  return t.occupancy[t.index(cache.grid().local_of(c))];
}

// The map frame and its update written the straightforward way (a cell at a time, a separate guard
// layer), as they were before being made faster: the fast ones must give the same cells and values.
void reference_trace(MapFrame& f, const std::vector<std::uint8_t>& guarded, double ax, double ay, double bx,
                     double by) {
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
  std::int64_t steps = std::abs(ex - ix) + std::abs(ey - iy);
  while (steps-- >= 0 && !(ix == ex && iy == ey)) {
    if (ix >= 0 && iy >= 0 && ix < f.width && iy < f.height) {
      const std::size_t k = static_cast<std::size_t>(iy) * f.width + ix;
      if (f.cells[k] != FrameCell::kHit && (guarded.empty() || guarded[k] == 0))
        f.cells[k] = FrameCell::kFree;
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

MapFrame reference_frame(const TileGrid& grid, const OccupancyVector& scan, const Pose2& T_map_car,
                         const MapFrameOptions& options) {
  MapFrame f;
  const Vec2 sensor = T_map_car.apply(scan.sensor_origin_car);
  std::vector<Vec2> hits;
  std::vector<float> from;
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
  const CellIndex lo = grid.cell_of({min_x, min_y}), hi = grid.cell_of({max_x, max_y});
  f.origin = lo;
  f.width = static_cast<int>(hi.x - lo.x + 1);
  f.height = static_cast<int>(hi.y - lo.y + 1);
  f.cells.assign(static_cast<std::size_t>(f.width) * f.height, FrameCell::kUnknown);
  f.rays = hits.size();
  const double inv = grid.inverse_resolution();
  for (const Vec2& w : hits) {
    const CellIndex c = grid.cell_of(w);
    f.cells[static_cast<std::size_t>(c.y - lo.y) * f.width + (c.x - lo.x)] = FrameCell::kHit;
  }
  std::vector<std::uint8_t> guarded;
  if (const int g = options.hit_guard_cells; g > 0) {
    guarded.assign(f.cells.size(), 0);
    for (const Vec2& w : hits) {
      const CellIndex c = grid.cell_of(w);
      const int x = static_cast<int>(c.x - lo.x), y = static_cast<int>(c.y - lo.y);
      for (int v = std::max(0, y - g); v <= std::min(f.height - 1, y + g); ++v)
        for (int u = std::max(0, x - g); u <= std::min(f.width - 1, x + g); ++u)
          guarded[static_cast<std::size_t>(v) * f.width + u] = 1;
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
    reference_trace(f, guarded, sx + ux * start, sy + uy * start, sx + ux * end, sy + uy * end);
  }
  return f;
}

// Eq. 2 cell by cell over the frame, on a copy of each tile.
MapUpdateStats reference_apply(std::map<TileKey, Tile>& tiles, const TileGrid& grid, const MapFrame& frame,
                               const MapUpdateOptions& options) {
  MapUpdateStats stats;
  stats.rays = frame.rays;
  for (int y = 0; y < frame.height; ++y)
    for (int x = 0; x < frame.width; ++x) {
      const FrameCell v = frame.at(x, y);
      if (v == FrameCell::kUnknown) continue;
      (v == FrameCell::kHit ? stats.hit_cells : stats.free_cells)++;
      const CellIndex c{frame.origin.x + x, frame.origin.y + y};
      Tile& t = tiles.at(grid.tile_of(c));
      const std::size_t i = t.index(grid.local_of(c));
      if (options.respect_mask && t.has_mask() && t.fixed[i] != 0) {
        ++stats.masked_cells;
        continue;
      }
      const std::uint8_t u = update_cell(t.occupancy[i], v, options.delta);
      if (u != t.occupancy[i]) ++stats.changed_cells;
      t.occupancy[i] = u;
    }
  return stats;
}

// Scans like a drive's: walls and parked cars around the car at random poses, with free_from, across tile
// borders and negative coordinates; with and without the guard band, mask respected or not.
TEST(MapFrame, FastFrameAndUpdateEqualTheStraightforwardOnes) {
  testing::TempDir dir("frame_reference");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, {});
  const TileGrid& grid = cache.grid();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::map<TileKey, Tile> reference;
  for (int trial = 0; trial < 24; ++trial) {
    OccupancyVector scan;
    scan.sensor_origin_car = {1.2, 0.0};
    const int n = 300 + static_cast<int>(uni(rng) * 1500);
    for (int i = 0; i < n; ++i) {
      const double a = uni(rng) * 2.0 * M_PI, r = 1.5 + 40.0 * uni(rng) * uni(rng);
      scan.points.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
      scan.free_from.push_back(static_cast<float>(uni(rng) < 0.3 ? 0.5 * uni(rng) : 0.0));
    }
    if (trial % 5 == 0) scan.points.push_back({std::numeric_limits<float>::quiet_NaN(), 1.0f});
    if (trial % 5 == 0) scan.free_from.push_back(0.0f);
    const Pose2 T_map_car{-30.0 + 60.0 * uni(rng), -30.0 + 60.0 * uni(rng), 2.0 * M_PI * uni(rng)};
    MapFrameOptions fo;
    fo.hit_guard_cells = trial % 3;
    fo.free_margin_m = trial % 2 == 0 ? 0.15 : 0.0;
    const MapFrame fast = build_map_frame(grid, scan, T_map_car, fo);
    const MapFrame slow = reference_frame(grid, scan, T_map_car, fo);
    ASSERT_EQ(fast.origin, slow.origin) << trial;
    ASSERT_EQ(fast.width, slow.width) << trial;
    ASSERT_EQ(fast.height, slow.height) << trial;
    ASSERT_EQ(fast.rays, slow.rays) << trial;
    ASSERT_TRUE(fast.cells == slow.cells) << trial;
    ASSERT_GT(fast.count(FrameCell::kFree), 1000u) << trial;

    // Some tiles get a mask with fixed cells (the update must skip them).
    const CellIndex last{fast.origin.x + fast.width - 1, fast.origin.y + fast.height - 1};
    for (std::int32_t ty = grid.tile_of(fast.origin).y; ty <= grid.tile_of(last).y; ++ty)
      for (std::int32_t tx = grid.tile_of(fast.origin).x; tx <= grid.tile_of(last).x; ++tx) {
        Tile& t = cache.require({tx, ty});
        if (!reference.count(t.key)) {
          if ((tx + ty) % 2 == 0) {
            t.ensure_mask();
            for (std::size_t i = 0; i < t.fixed.size(); i += 7) t.fixed[i] = 1;
          }
          reference.emplace(t.key, t);
        }
      }
    const MapUpdateOptions uo{trial % 4 == 0 ? 10 : 6, trial % 2 == 0};
    const MapUpdateStats a = apply_map_frame(cache, fast, uo);
    const MapUpdateStats b = reference_apply(reference, grid, slow, uo);
    EXPECT_EQ(a.hit_cells, b.hit_cells) << trial;
    EXPECT_EQ(a.free_cells, b.free_cells) << trial;
    EXPECT_EQ(a.changed_cells, b.changed_cells) << trial;
    EXPECT_EQ(a.masked_cells, b.masked_cells) << trial;
    for (const auto& [key, t] : reference) ASSERT_TRUE(cache.require(key).occupancy == t.occupancy) << trial;
  }
}

TEST(MapFrame, HitCellsOccupiedCrossedCellsFreeRestUnknown) {
  const TileGrid grid;
  const MapFrame f = build_map_frame(grid, scan_of({{1.05f, 0.05f}}), Pose2{}, {0.0, 0});
  EXPECT_EQ(f.origin, (CellIndex{0, 0}));
  EXPECT_EQ(f.width, 11);
  EXPECT_EQ(f.at(10, 0), FrameCell::kHit);
  for (int x = 0; x < 10; ++x) EXPECT_EQ(f.at(x, 0), FrameCell::kFree) << x;
  EXPECT_EQ(f.count(FrameCell::kHit), 1u);
  EXPECT_EQ(f.count(FrameCell::kFree), 10u);
}

TEST(MapFrame, DiagonalRaysLeaveNoGapAndHitWinsOverCrossed) {
  const TileGrid grid;
  // The second ray crosses the first ray's hit cell: it stays a hit.
  const MapFrame f =
      build_map_frame(grid, scan_of({{1.05f, 0.05f}, {2.05f, 0.05f}, {-2.0f, 3.03f}}), Pose2{}, {0.0, 0});
  EXPECT_EQ(f.at(static_cast<int>(10 - f.origin.x), static_cast<int>(0 - f.origin.y)), FrameCell::kHit);
  // The diagonal ray to (-2.0, 3.03): consecutive free cells are 4-connected from the sensor to the hit.
  std::size_t free_cells = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) free_cells += f.at(x, y) == FrameCell::kFree;
  EXPECT_GE(free_cells, 20u + 30u + 10u);  // |dx| + |dy| cells for a 4-connected diagonal, plus the x rays
}

TEST(MapFrame, RaysFreeOnlyInsideTheHeightBandAndShortOfTheHit) {
  const TileGrid grid;
  OccupancyVector s = scan_of({{2.05f, 0.05f}});
  s.free_from = {0.5f};  // the beam entered the band halfway: it passed over whatever stands before
  const MapFrame f = build_map_frame(grid, s, Pose2{}, {0.15});
  EXPECT_EQ(f.at(20, 0), FrameCell::kHit);
  for (int x = 0; x < 10; ++x) EXPECT_EQ(f.at(x, 0), FrameCell::kUnknown) << x;
  for (int x = 10; x < 18; ++x) EXPECT_EQ(f.at(x, 0), FrameCell::kFree) << x;
  for (int x = 18; x < 20; ++x) EXPECT_EQ(f.at(x, 0), FrameCell::kUnknown) << x;  // within 0.15 m of the hit
}

// A wall along y = 1.0..1.1 seen at a grazing angle: the ray to its far end runs through the cells just in
// front of the wall for metres before its own hit, far beyond the free margin. Without the guard band it
// frees them (they are where the same scan's nearer points hit: the wall's near side erodes over many
// scans); with the guard, cells within hit_guard_cells of a hit of the scan are left alone, farther ones
// are still freed.
TEST(MapFrame, GuardBandKeepsRaysFromFreeingCellsBesideTheScansOwnHits) {
  const TileGrid grid;
  std::vector<Point2f> wall;
  for (int i = 0; i < 60; ++i) wall.push_back({1.0f + 0.1f * static_cast<float>(i) + 0.05f, 1.05f});
  wall.push_back({8.05f, 1.25f});  // one return just past the wall's end, 0.2 m beyond its line
  const auto state_at = [&](const MapFrame& f, double x, double y) {
    const CellIndex c = grid.cell_of({x, y});
    return f.at(static_cast<int>(c.x - f.origin.x), static_cast<int>(c.y - f.origin.y));
  };
  MapFrameOptions plain;
  plain.free_margin_m = 0.15;
  plain.hit_guard_cells = 0;
  MapFrameOptions guarded = plain;
  guarded.hit_guard_cells = 2;
  const MapFrame a = build_map_frame(grid, scan_of(wall), Pose2{}, plain);
  const MapFrame b = build_map_frame(grid, scan_of(wall), Pose2{}, guarded);
  // The cell just in front of the wall at x = 5: crossed by the rays to the wall's far part.
  EXPECT_EQ(state_at(a, 5.05, 0.95), FrameCell::kFree);
  EXPECT_EQ(state_at(b, 5.05, 0.95), FrameCell::kUnknown);
  // Far from any hit the rays still free (the near part of every ray).
  EXPECT_EQ(state_at(b, 1.05, 0.35), FrameCell::kFree);
  EXPECT_EQ(state_at(b, 3.05, 0.55), FrameCell::kFree);
  EXPECT_LT(b.count(FrameCell::kFree), a.count(FrameCell::kFree));
  EXPECT_EQ(b.count(FrameCell::kHit), a.count(FrameCell::kHit));
}

TEST(MapUpdate, Equation2MovesEachObservedCellByDeltaOncePerScan) {
  testing::TempDir dir("update");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, {});
  // Two points in the same cell must still add delta only once.
  const OccupancyVector scan = scan_of({{1.05f, 0.05f}, {1.07f, 0.02f}});
  const MapUpdateStats s =
      apply_map_frame(cache, build_map_frame(cache.grid(), scan, Pose2{}, {0.0, 0}), {6, true});
  EXPECT_EQ(s.hit_cells, 1u);
  EXPECT_EQ(s.free_cells, 10u);
  EXPECT_EQ(value_at(cache, {1.05, 0.05}), 56);
  EXPECT_EQ(value_at(cache, {0.55, 0.05}), 44);
  EXPECT_EQ(value_at(cache, {0.55, 0.25}), 50);  // not observed
  // Repeated scans saturate at the bounds of 0..100.
  for (int i = 0; i < 20; ++i)
    apply_map_frame(cache, build_map_frame(cache.grid(), scan, Pose2{}, {0.0, 0}), {6, true});
  EXPECT_EQ(value_at(cache, {1.05, 0.05}), 100);
  EXPECT_EQ(value_at(cache, {0.55, 0.05}), 0);
  cache.flush();
  EXPECT_EQ(store.load({0, 0})->occupancy[10], 100);
}

TEST(MapUpdate, FixedMaskCellsNeverChangeUnlessTheMaskIsIgnored) {
  testing::TempDir dir("mask");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, {});
  Tile& t = cache.require({0, 0});
  t.ensure_mask();
  t.fixed[t.index({5, 0})] = 1;   // a crossed cell
  t.fixed[t.index({10, 0})] = 1;  // the hit cell
  t.occupancy[t.index({10, 0})] = 30;
  const OccupancyVector scan = scan_of({{1.05f, 0.05f}});
  const MapUpdateStats s =
      apply_map_frame(cache, build_map_frame(cache.grid(), scan, Pose2{}, {0.0, 0}), {6, true});
  EXPECT_EQ(s.masked_cells, 2u);
  EXPECT_EQ(value_at(cache, {1.05, 0.05}), 30);
  EXPECT_EQ(value_at(cache, {0.55, 0.05}), 50);
  EXPECT_EQ(value_at(cache, {0.45, 0.05}), 44);
  apply_map_frame(cache, build_map_frame(cache.grid(), scan, Pose2{}, {0.0, 0}), {6, false});
  EXPECT_EQ(value_at(cache, {1.05, 0.05}), 36);
  EXPECT_EQ(value_at(cache, {0.55, 0.05}), 44);
}

TEST(MapUpdate, WorksAcrossTileBordersAndNegativeCoordinates) {
  testing::TempDir dir("border");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, {});
  const Pose2 T_map_car{0.3, -0.2, 3.0};  // facing roughly -x: the ray crosses from tile (0,-1) into (-1,-1)
  const OccupancyVector scan = scan_of({{2.0f, 0.0f}});
  apply_map_frame(cache, build_map_frame(cache.grid(), scan, T_map_car, {0.0, 0}), {});
  const Vec2 hit = T_map_car.apply({2.0, 0.0});
  EXPECT_EQ(value_at(cache, hit), 56);
  EXPECT_EQ(value_at(cache, T_map_car.apply({1.0, 0.0})), 44);
  cache.flush();
  EXPECT_TRUE(store.load({-1, -1}).has_value());
  EXPECT_TRUE(store.load({0, -1}).has_value());
}

}  // namespace
}  // namespace perennial::map
