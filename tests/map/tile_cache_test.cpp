#include "perennial/map/tile_cache.hpp"

#include <gtest/gtest.h>

#include "perennial/core/error.hpp"
#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

TEST(TileCache, LoadsTheDiscCountsHitsAndAbsentTiles) {
  testing::TempDir dir("cache");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  Tile t = Tile::unknown({0, 0}, 300);
  t.occupancy[5] = 90;
  store.save(t);
  TileCache cache(store, {});
  // A 20 m disc at the centre of tile (0,0) reaches its four neighbours but not the diagonal ones (21.2 m).
  cache.require_disc({15.0, 15.0}, 20.0);
  EXPECT_EQ(cache.size(), 5u);
  EXPECT_EQ(cache.find({-1, -1}), nullptr);
  EXPECT_EQ(cache.stats().loads, 1u);
  EXPECT_EQ(cache.stats().absent, 4u);
  EXPECT_EQ(cache.find({0, 0})->occupancy[5], 90);
  EXPECT_EQ(cache.find({-1, 0})->occupancy[5], kUnknownValue);
  cache.require_disc({15.0, 15.0}, 20.0);
  EXPECT_EQ(cache.stats().hits, 5u);
  EXPECT_GT(cache.memory_bytes(), 5u * 90000u);
}

TEST(TileCache, KeepsTilesKScansAfterLastUseThenEvictsWithWriteBack) {
  testing::TempDir dir("evict");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, TileCacheOptions{3, 64, true});
  cache.require({4, 4}).occupancy[0] = 100;
  cache.mark_dirty({4, 4});
  cache.end_scan();  // used in scan 0
  for (int s = 1; s <= 3; ++s) {
    cache.require({0, 0});
    cache.end_scan();
    ASSERT_NE(cache.find({4, 4}), nullptr) << "evicted after only " << s << " scans";
  }
  EXPECT_FALSE(store.load({4, 4}).has_value());  // still only in memory
  cache.require({0, 0});
  cache.end_scan();  // scan 4: more than 3 scans since last use
  EXPECT_EQ(cache.find({4, 4}), nullptr);
  EXPECT_EQ(cache.stats().evictions, 1u);
  EXPECT_EQ(cache.stats().write_backs, 1u);
  const auto written = store.load({4, 4});
  ASSERT_TRUE(written.has_value());
  EXPECT_EQ(written->occupancy[0], 100);
  // An unmodified tile is evicted without a write.
  EXPECT_FALSE(store.load({0, 0}).has_value());
}

TEST(TileCache, MemoryBoundEvictsLeastRecentlyUsedFirst) {
  testing::TempDir dir("lru");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  TileCache cache(store, TileCacheOptions{100, 2, true});
  cache.require({0, 0});
  cache.end_scan();
  cache.require({1, 0});
  cache.end_scan();
  cache.require({2, 0});
  cache.end_scan();
  EXPECT_EQ(cache.size(), 2u);
  EXPECT_EQ(cache.find({0, 0}), nullptr);  // the oldest went first
  EXPECT_NE(cache.find({2, 0}), nullptr);
  EXPECT_EQ(cache.stats().forced_evictions, 1u);
  // Tiles used in the current scan are never evicted, even over the bound.
  cache.require({5, 0});
  cache.require({6, 0});
  cache.require({7, 0});
  cache.end_scan();
  EXPECT_EQ(cache.size(), 3u);
}

TEST(TileCache, FlushWritesDirtyTilesAndCorruptTilesAreNeverBlanked) {
  testing::TempDir dir("flush");
  TileStore store = TileStore::create(dir.path, MapMetadata{});
  {
    TileCache cache(store, {});
    cache.require({1, 1}).occupancy[7] = 3;
    cache.mark_dirty({1, 1});
    cache.flush();
    EXPECT_EQ(store.load({1, 1})->occupancy[7], 3);
    EXPECT_EQ(cache.stats().write_backs, 1u);
  }
  std::filesystem::resize_file(store.occupancy_path({1, 1}), 100);
  TileCache cache(store, {});
  EXPECT_THROW(cache.require({1, 1}), InputError);
  EXPECT_EQ(cache.find({1, 1}), nullptr);
}

}  // namespace
}  // namespace perennial::map
