#include "perennial/map/map_frame.hpp"

#include <gtest/gtest.h>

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
