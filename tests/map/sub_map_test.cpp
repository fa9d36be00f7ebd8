#include "perennial/map/sub_map.hpp"

#include <gtest/gtest.h>

#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

TEST(SubMap, AssemblesAcrossTilesWithMaskAndUnknownForMissingTiles) {
  testing::TempDir dir("submap");
  TileStore store = TileStore::create(dir.path, MapMetadata{Georeference(), TileGridOptions{3.0, 0.1}});
  TileCache cache(store, {});
  // Every cell of tiles (-1..0, -1..0) gets a value derived from its global index; tile (0,-1) has a mask.
  const TileGrid& grid = store.grid();
  for (TileKey key : {TileKey{-1, -1}, TileKey{0, -1}, TileKey{-1, 0}}) {
    Tile& t = cache.require(key);
    if (key == TileKey{0, -1}) t.ensure_mask();
    for (int y = 0; y < t.side; ++y)
      for (int x = 0; x < t.side; ++x) {
        const CellIndex c = grid.global_of(key, {x, y});
        t.occupancy[t.index({x, y})] = static_cast<std::uint8_t>(((c.x * 31 + c.y * 17) % 101 + 101) % 101);
        if (t.has_mask()) t.fixed[t.index({x, y})] = static_cast<std::uint8_t>((x + y) % 2);
      }
  }
  const SubMap sub = SubMap::assemble(cache, CellIndex{-45, -40}, 70, 75);
  int checked = 0;
  for (int iy = 0; iy < sub.height(); ++iy)
    for (int ix = 0; ix < sub.width(); ++ix) {
      const CellIndex c{sub.origin().x + ix, sub.origin().y + iy};
      const TileKey key = grid.tile_of(c);
      const Tile* t = cache.find(key);
      if (t == nullptr) {
        ASSERT_EQ(sub.occupancy(ix, iy), kUnknownValue);
        ASSERT_FALSE(sub.fixed(ix, iy));
      } else {
        ASSERT_EQ(sub.occupancy(ix, iy), t->occupancy[t->index(grid.local_of(c))]);
        ASSERT_EQ(sub.fixed(ix, iy), t->is_fixed(grid.local_of(c)));
        ++checked;
      }
    }
  EXPECT_EQ(checked, 900 + 25 * 30 + 900);  // the window cuts tile (0,-1) to 25 columns
}

TEST(SubMap, DiscAssemblyCoversTheRadius) {
  testing::TempDir dir("disc");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, {});
  cache.require_disc({-3.0, 4.0}, 30.0);
  const SubMap sub = SubMap::assemble(cache, {-3.0, 4.0}, 30.0);
  EXPECT_EQ(sub.width(), 601);
  EXPECT_EQ(sub.height(), 601);
  EXPECT_NEAR(sub.origin_m().x, -33.0, 0.1);
  EXPECT_NEAR(sub.origin_m().y, -26.0, 0.1);
}

}  // namespace
}  // namespace perennial::map
