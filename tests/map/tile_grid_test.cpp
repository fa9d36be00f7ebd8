#include "perennial/map/tile_grid.hpp"

#include <gtest/gtest.h>

#include <random>

#include "perennial/core/error.hpp"

namespace perennial::map {
namespace {

TEST(TileGrid, DefaultsAreThePapers) {
  const TileGrid grid;
  EXPECT_DOUBLE_EQ(grid.options().tile_size_m, 30.0);
  EXPECT_DOUBLE_EQ(grid.resolution(), 0.10);
  EXPECT_EQ(grid.cells_per_side(), 300);
}

TEST(TileGrid, NegativeCoordinatesFloorTowardMinusInfinity) {
  const TileGrid grid;
  EXPECT_EQ(grid.cell_of({-0.01, 0.01}), (CellIndex{-1, 0}));
  EXPECT_EQ(grid.tile_of(CellIndex{-1, 0}), (TileKey{-1, 0}));
  EXPECT_EQ(grid.local_of(CellIndex{-1, 0}), (LocalCell{299, 0}));
  EXPECT_EQ(grid.tile_of(Vec2{-30.0, -30.01}), (TileKey{-1, -2}));
  EXPECT_EQ(grid.tile_of(Vec2{29.99, 30.0}), (TileKey{0, 1}));
  EXPECT_EQ(floor_div(-300, 300), -1);
  EXPECT_EQ(floor_div(-301, 300), -2);
  EXPECT_EQ(floor_div(299, 300), 0);
}

TEST(TileGrid, WorldCellTileRoundTrip) {
  const TileGrid grid;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-500.0, 500.0);
  for (int i = 0; i < 10000; ++i) {
    const Vec2 p{u(rng), u(rng)};
    const CellIndex c = grid.cell_of(p);
    const TileKey t = grid.tile_of(c);
    const LocalCell l = grid.local_of(c);
    ASSERT_GE(l.x, 0);
    ASSERT_LT(l.x, 300);
    ASSERT_GE(l.y, 0);
    ASSERT_LT(l.y, 300);
    ASSERT_EQ(grid.global_of(t, l), c);
    const Vec2 center = grid.cell_center(c);
    ASSERT_LE(std::abs(center.x - p.x), 0.05 + 1e-9);
    ASSERT_LE(std::abs(center.y - p.y), 0.05 + 1e-9);
    ASSERT_EQ(grid.cell_of(center), c);
    const Vec2 o = grid.tile_origin(t);
    ASSERT_LE(o.x, p.x + 1e-9);
    ASSERT_GT(o.x + 30.0, p.x - 1e-9);
  }
}

TEST(TileGrid, OtherSizesAndValidation) {
  const TileGrid grid(TileGridOptions{10.0, 0.05});
  EXPECT_EQ(grid.cells_per_side(), 200);
  EXPECT_EQ(grid.tile_of(Vec2{-10.0, 9.99}), (TileKey{-1, 0}));
  EXPECT_THROW(TileGrid(TileGridOptions{30.0, 0.07}), OptionsError);
  EXPECT_THROW(TileGrid(TileGridOptions{30.0, -0.1}), OptionsError);
}

TEST(TileGrid, TilesInDiscCoverExactlyTheTouchedTiles) {
  const TileGrid grid;
  // A 40 m disc around (1, 1) touches the 3x3 block around tile (0,0) but not the far corners beyond it.
  const auto keys = grid.tiles_in_disc({1.0, 1.0}, 40.0);
  EXPECT_NE(std::find(keys.begin(), keys.end(), TileKey{-2, 0}), keys.end());
  EXPECT_EQ(std::find(keys.begin(), keys.end(), TileKey{-2, -2}), keys.end());  // corner (-30,-30) is 44 m away
  EXPECT_EQ(grid.tiles_in_disc({15.0, 15.0}, 5.0).size(), 1u);
  EXPECT_EQ(grid.tiles_in_disc({0.0, 0.0}, 0.5).size(), 4u);
}

}  // namespace
}  // namespace perennial::map
