// The learned mask on synthetic cells: a wall seen every day becomes fixed, a car parked on some days does
// not, a car that leaves is released, and the statistics survive the disk.
#include "perennial/map/stationarity.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "perennial/core/error.hpp"
#include "test_map_dir.hpp"

namespace perennial {
namespace {

namespace fs = std::filesystem;

/// A row of points at map x, map y in [y0, y1], into the frame of a car at T_map_car.
void add_row(OccupancyVector& v, const Pose2& T_map_car, double x, double y0, double y1) {
  const Pose2 T_car_map = T_map_car.inverse();
  for (double y = y0; y <= y1 + 1e-9; y += 0.02) {
    const Vec2 p = T_car_map.apply({x, y});
    v.points.push_back({static_cast<float>(p.x), static_cast<float>(p.y)});
  }
}

/// What the car sees from T_map_car on one day: a wall at x = 5.05 (y -1..1) always; and either a car side
/// at x = 3.05 (y 2..3) or, when the car is away, the lot's far wall at x = 6.05 (y 4..6) through its space.
OccupancyVector day_scan(bool car, const Pose2& T_map_car) {
  OccupancyVector v;
  add_row(v, T_map_car, 5.05, -1.0, 1.0);
  if (car)
    add_row(v, T_map_car, 3.05, 2.0, 3.0);
  else
    add_row(v, T_map_car, 6.05, 4.0, 6.0);
  return v;
}

struct Lot {
  testing::TempDir dir{"stationarity"};
  map::TileStore store = map::TileStore::create(dir.path, map::MapMetadata{});
  map::StationarityOptions options;
  map::TileGrid grid = store.grid();
  /// Learns one day: the scan seen from two poses a little apart (two observations of each cell).
  void learn(map::StationarityMap& stats, int day, bool car) const {
    map::DayObservations obs(grid, options);
    for (const Pose2& pose : {Pose2{0.0, 0.0, 0.0}, Pose2{-1.0, 0.0, 0.2}})
      EXPECT_TRUE(obs.add_scan(day_scan(car, pose), pose));
    const Pose2 near{-0.7, 0.0, 0.0};  // closer than every_m to the last one: skipped
    EXPECT_FALSE(obs.add_scan(day_scan(car, near), near));
    stats.add_day("day-" + std::to_string(day), obs, options);
  }
  [[nodiscard]] bool fixed_at(const map::StationarityMap& stats, Vec2 p) const {
    const map::CellIndex c = grid.cell_of(p);
    const auto it = stats.tiles().find(grid.tile_of(c));
    if (it == stats.tiles().end()) return false;
    const map::LocalCell l = grid.local_of(c);
    return map::is_fixed(it->second, static_cast<std::size_t>(l.y) * it->second.side + l.x, options);
  }
  [[nodiscard]] const map::StationarityTile& tile_at(const map::StationarityMap& stats, Vec2 p) const {
    return stats.tiles().at(grid.tile_of(p));
  }
  [[nodiscard]] std::size_t index_at(Vec2 p) const {
    const map::LocalCell l = grid.local_of(grid.cell_of(p));
    return static_cast<std::size_t>(l.y) * grid.cells_per_side() + l.x;
  }
};

const Vec2 kWall{5.05, 0.5}, kCar{3.05, 2.5}, kFarWall{6.05, 5.0}, kCrossed{2.0, 0.3};

TEST(Stationarity, WallEveryDayIsFixedCarOnSomeDaysIsNot) {
  Lot lot;
  map::StationarityMap stats = map::StationarityMap::open(lot.store);
  EXPECT_TRUE(stats.tiles().empty());
  const bool car_days[] = {true, false, true, true, false};
  for (int d = 0; d < 5; ++d) {
    lot.learn(stats, d + 1, car_days[d]);
    // Not before min_days_observed (3) days, then fixed: the wall; never: the car.
    EXPECT_EQ(lot.fixed_at(stats, kWall), d + 1 >= 3) << "day " << d + 1;
    EXPECT_FALSE(lot.fixed_at(stats, kCar)) << "day " << d + 1;
    EXPECT_FALSE(lot.fixed_at(stats, kCrossed)) << "day " << d + 1;
  }
  const auto& t = lot.tile_at(stats, kCar);
  const std::size_t car = lot.index_at(kCar), wall = lot.index_at(kWall);
  EXPECT_EQ(t.days_observed[car], 5);
  EXPECT_EQ(t.days_occupied[car], 3);
  EXPECT_EQ(t.switches[car], 3);  // car, away, car, car, away
  EXPECT_EQ(t.last_state[car], map::StationarityTile::kFree);
  EXPECT_EQ(t.days_occupied[wall], 5);
  EXPECT_EQ(t.switches[wall], 0);
  EXPECT_EQ(t.hits[wall], 10u);  // two scans a day
  // The far wall is seen only when the car is away: 2 observed days, not enough to decide.
  EXPECT_EQ(lot.tile_at(stats, kFarWall).days_observed[lot.index_at(kFarWall)], 2);
  EXPECT_FALSE(lot.fixed_at(stats, kFarWall));
  EXPECT_EQ(stats.days().size(), 5u);
}

TEST(Stationarity, ACarThatStaysThreeDaysIsReleasedWhenItLeaves) {
  Lot lot;
  map::StationarityMap stats = map::StationarityMap::open(lot.store);
  for (int d = 1; d <= 3; ++d) lot.learn(stats, d, true);
  EXPECT_TRUE(lot.fixed_at(stats, kCar));  // indistinguishable from a structure so far
  map::MaskWriteStats m = stats.write_mask(lot.store, lot.options);
  EXPECT_GT(m.fixed_cells, 0u);
  auto tile = lot.store.load(lot.grid.tile_of(kCar));
  ASSERT_TRUE(tile && tile->has_mask());
  EXPECT_TRUE(tile->is_fixed(lot.grid.local_of(lot.grid.cell_of(kCar))));
  EXPECT_TRUE(tile->is_fixed(lot.grid.local_of(lot.grid.cell_of(kWall))));
  lot.learn(stats, 4, false);  // seen free: released, although 3 of 4 days were occupied
  EXPECT_FALSE(lot.fixed_at(stats, kCar));
  m = stats.write_mask(lot.store, lot.options);
  tile = lot.store.load(lot.grid.tile_of(kCar));
  ASSERT_TRUE(tile && tile->has_mask());
  EXPECT_FALSE(tile->is_fixed(lot.grid.local_of(lot.grid.cell_of(kCar))));
  EXPECT_TRUE(tile->is_fixed(lot.grid.local_of(lot.grid.cell_of(kWall))));
  // The car is back for good: 5 of 6 days occupied is under 90 %, so it stays a car.
  lot.learn(stats, 5, true);
  lot.learn(stats, 6, true);
  EXPECT_FALSE(lot.fixed_at(stats, kCar));
}

TEST(Stationarity, StatisticsRoundTripAndLearningContinuesAfterReopening) {
  Lot lot;
  {
    map::StationarityMap stats = map::StationarityMap::open(lot.store);
    lot.learn(stats, 1, true);
    lot.learn(stats, 2, false);
    stats.save();
  }
  map::StationarityMap again = map::StationarityMap::open(lot.store);
  EXPECT_TRUE(again.has_day("day-1"));
  EXPECT_TRUE(again.has_day("day-2"));
  EXPECT_FALSE(again.has_day("day-3"));
  const auto& t = lot.tile_at(again, kCar);
  EXPECT_EQ(t.days_observed[lot.index_at(kCar)], 2);
  EXPECT_EQ(t.days_occupied[lot.index_at(kCar)], 1);
  EXPECT_EQ(t.last_state[lot.index_at(kCar)], map::StationarityTile::kFree);
  lot.learn(again, 3, true);
  EXPECT_TRUE(lot.fixed_at(again, kWall));
  // The header line names the format and version.
  const fs::path file = again.directory() / "stat_0_0.bin";
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "perennial-stationarity 1 300");
}

TEST(Stationarity, CorruptStatisticsAreAnErrorNamingTheFile) {
  Lot lot;
  map::StationarityMap stats = map::StationarityMap::open(lot.store);
  lot.learn(stats, 1, true);
  stats.save();
  const fs::path file = stats.directory() / "stat_0_0.bin";
  fs::resize_file(file, fs::file_size(file) / 2);
  try {
    (void)map::StationarityMap::open(lot.store);
    FAIL() << "a truncated statistics tile was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stat_0_0.bin"), std::string::npos) << e.what();
  }
  std::ofstream(file, std::ios::binary | std::ios::trunc) << "perennial-stationarity 2 300\n";
  EXPECT_THROW((void)map::StationarityMap::open(lot.store), InputError);
}

TEST(Stationarity, OptionsAreValidated) {
  map::StationarityOptions o;
  EXPECT_NO_THROW(o.validate());
  o.min_occupied_day_share = 0.0;
  EXPECT_THROW(o.validate(), OptionsError);
  o = {};
  o.min_days_observed = 0;
  EXPECT_THROW(o.validate(), OptionsError);
  o = {};
  o.day_occupied_ratio = 1.0;
  EXPECT_THROW(o.validate(), OptionsError);
}

}  // namespace
}  // namespace perennial
