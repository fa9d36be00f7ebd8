// The map-against-truth check: recall over the outline cells the map observed and over the cells the
// true-pose reference saw, and the spurious share.
#include "perennial/mapping/map_truth.hpp"

#include <gtest/gtest.h>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/map/tile.hpp"

namespace perennial::mapping {
namespace {

/// Sets the cells [cx0, cx1] x [cy0, cy1] (global indices) of a map to v.
void paint(map::TileStore& store, int cx0, int cx1, int cy0, int cy1, std::uint8_t v) {
  const map::TileGrid& g = store.grid();
  for (int y = cy0; y <= cy1; ++y)
    for (int x = cx0; x <= cx1; ++x) {
      const map::CellIndex c{x, y};
      const map::TileKey k = g.tile_of(c);
      map::Tile t = store.load(k).value_or(map::Tile::unknown(k, g.cells_per_side()));
      t.occupancy[t.index(g.local_of(c))] = v;
      store.save(t);
    }
}

TEST(MapTruthTest, RecallOverObservedAndObservableOutlineCells) {
  testing::TempDir dir("map_truth");
  map::TileStore map = map::TileStore::create(dir.path / "map", map::MapMetadata{});
  map::TileStore ref = map::TileStore::create(dir.path / "ref", map::MapMetadata{});
  // A 6 m x 2 m box of 0.10 m cells; its south side (y = 0.02) runs through the cells of row 0, columns
  // 0..60. The drive faced its middle only.
  const Polygon box{{0.02, 0.02}, {6.02, 0.02}, {6.02, 2.02}, {0.02, 2.02}};
  // The reference (true poses) saw the side at columns 10..39. The map saw free space in front of it
  // (rows -4..-1, columns 5..49), marks the side occupied at columns 10..24 and one cell off (row -1) at
  // columns 25..34, and holds a 1 m ghost in the open.
  paint(ref, 10, 39, 0, 0, 90);
  paint(map, 5, 49, -4, -1, 10);
  paint(map, 10, 24, 0, 0, 90);
  paint(map, 25, 34, -1, -1, 90);
  paint(map, 100, 109, 100, 100, 90);
  const MapTruthResult r = check_map_against_truth(map, {box}, {box}, {}, {}, &ref);
  // Observed: outline columns with a known map cell in their 3x3 block: 4..50.
  EXPECT_EQ(r.structure_cells, 47u);
  EXPECT_EQ(r.structure_occupied, 15u);       // columns 10..24
  EXPECT_EQ(r.structure_occupied_near, 27u);  // columns 9..35
  // Observable: outline columns with a reference hit in their 3x3 block: 9..40.
  EXPECT_EQ(r.observable_cells, 32u);
  EXPECT_EQ(r.observable_occupied, 15u);
  EXPECT_EQ(r.observable_occupied_near, 27u);
  EXPECT_GT(r.observable_recall_near(), r.recall_near());
  EXPECT_EQ(r.occupied_cells, 35u);
  EXPECT_EQ(r.occupied_structure, 25u);  // the off row is within tolerance of the box
  EXPECT_EQ(r.occupied_other, 10u);      // the ghost
  // Without a reference nothing is observable; a reference of another cell size is refused.
  EXPECT_EQ(check_map_against_truth(map, {box}, {box}, {}).observable_cells, 0u);
  map::TileGridOptions fine;
  fine.resolution_m = 0.05;
  const map::TileStore other = map::TileStore::create(dir.path / "fine", map::MapMetadata{{}, fine});
  EXPECT_THROW((void)check_map_against_truth(map, {box}, {box}, {}, {}, &other), OptionsError);
}

}  // namespace
}  // namespace perennial::mapping
