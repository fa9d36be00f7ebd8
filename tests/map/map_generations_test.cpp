// Generations of a map folder: atomic commits, readable history, rollback, prune, the writer lock.
#include "perennial/map/map_generations.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <random>
#include <thread>

#include "perennial/core/error.hpp"
#include "perennial/map/map_export_region.hpp"
#include "perennial/map/map_lock.hpp"
#include "perennial/map/tile_cache.hpp"
#include "perennial/map/tile_store.hpp"
#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

namespace fs = std::filesystem;

constexpr int kSide = 50;  // 5 m tiles of 10 cm: small and fast

MapMetadata small_map() {
  MapMetadata m;
  m.grid = TileGridOptions{5.0, 0.1};
  return m;
}

/// Writes `n` tiles (keys (i, 0)) all set to `value` as one drive's update.
void drive(TileStore& store, int n, std::uint8_t value, const std::string& name = "day") {
  TileCache cache(store, {});
  cache.set_commit_info({name, "all"});
  for (int i = 0; i < n; ++i) {
    Tile& t = cache.require({i, 0});
    std::fill(t.occupancy.begin(), t.occupancy.end(), value);
    cache.mark_dirty({i, 0});
  }
  cache.flush();
}

/// What a fresh reader sees: the value of every tile (keys (i, 0)), -1 for a missing tile.
std::vector<int> snapshot(const fs::path& dir, int n) {
  const TileStore s = TileStore::open(dir);
  std::vector<int> v;
  for (int i = 0; i < n; ++i) {
    const auto t = s.load({i, 0});
    if (!t) {
      v.push_back(-1);
      continue;
    }
    // A tile must be uniform: a mix inside a tile would be a torn write.
    for (const std::uint8_t c : t->occupancy) EXPECT_EQ(c, t->occupancy[0]);
    v.push_back(t->occupancy[0]);
  }
  return v;
}

TEST(MapGenerations, TileNamesRoundTripOrAreRejected) {
  EXPECT_EQ(parse_plain_tile_name("tile_-3_12.png"), (TileKey{-3, 12}));
  EXPECT_FALSE(parse_plain_tile_name("tile_050_0.png"));
  EXPECT_FALSE(parse_plain_tile_name("tile_+5_0.png"));
  EXPECT_FALSE(parse_plain_tile_name("tile_5_0.png.bak"));
  EXPECT_FALSE(parse_plain_tile_name("tile_99999999999_0.png"));
  EXPECT_EQ(parse_generation_tile_name("tile_1_2.g7.png")->second, 7);
  EXPECT_FALSE(parse_generation_tile_name("tile_1_2.g07.png"));
  EXPECT_FALSE(parse_generation_tile_name("tile_1_2.g0.png"));
}

TEST(MapGenerations, ALegacyMapIsGenerationZeroAndItsFilesStayAsTheyAre) {
  testing::TempDir dir("legacy");
  TileStore store = TileStore::create(dir.path, small_map());
  Tile t = Tile::unknown({0, 0}, kSide);
  t.occupancy.assign(t.occupancy.size(), 10);
  store.save(t);  // no generations yet: the plain file, as before
  EXPECT_TRUE(fs::exists(dir.path / "tiles" / "tile_0_0.png"));
  EXPECT_FALSE(fs::exists(dir.path / "HEAD"));
  EXPECT_EQ(store.generation(), 0);
  const auto before = fs::last_write_time(dir.path / "tiles" / "tile_0_0.png");
  drive(store, 2, 90);
  EXPECT_EQ(store.generation(), 1);
  EXPECT_EQ(read_head(dir.path), 1);
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{90, 90}));
  // The plain file of generation 0 was not touched: generation 0 is still readable.
  EXPECT_EQ(fs::last_write_time(dir.path / "tiles" / "tile_0_0.png"), before);
  EXPECT_EQ(TileStore::open(dir.path, 0).load({0, 0})->occupancy[0], 10);
  EXPECT_FALSE(TileStore::open(dir.path, 0).load({1, 0}).has_value());
}

TEST(MapGenerations, OlderGenerationsStayReadableAndUnchangedTilesAreShared) {
  testing::TempDir dir("history");
  TileStore store = TileStore::create(dir.path, small_map());
  drive(store, 3, 20, "day1");
  drive(store, 1, 70, "day2");  // changes tile (0,0) only
  const TileStore reader1 = TileStore::open(dir.path, 1);
  const TileStore reader2 = TileStore::open(dir.path);
  EXPECT_EQ(reader2.generation(), 2);
  EXPECT_EQ(reader1.load({0, 0})->occupancy[0], 20);
  EXPECT_EQ(reader2.load({0, 0})->occupancy[0], 70);
  EXPECT_EQ(reader2.load({2, 0})->occupancy[0], 20);
  EXPECT_EQ(reader1.occupancy_path({2, 0}), reader2.occupancy_path({2, 0}));  // shared, not copied
  EXPECT_NE(reader1.occupancy_path({0, 0}), reader2.occupancy_path({0, 0}));
  // A reader keeps its generation while another commit happens.
  drive(store, 3, 100, "day3");
  EXPECT_EQ(reader2.load({0, 0})->occupancy[0], 70);
  EXPECT_EQ(TileStore::open(dir.path).load({0, 0})->occupancy[0], 100);
  const auto log = list_generations(dir.path);
  ASSERT_EQ(log.size(), 4u);  // 0 (empty initial map), 1, 2, 3
  EXPECT_EQ(log[2].drive, "day2");
  EXPECT_EQ(log[2].mode, "all");
  EXPECT_EQ(log[2].parent, 1);
  EXPECT_EQ(log[2].tiles_written, 1u);
  EXPECT_EQ(log[2].cells_changed, static_cast<std::uint64_t>(kSide * kSide));
  EXPECT_EQ(log[1].cells_changed, static_cast<std::uint64_t>(3 * kSide * kSide));  // unknown -> 20
  EXPECT_FALSE(log[1].date.empty());
}

TEST(MapGenerations, AFailedTileWriteInTheMiddleOfACommitMakesNothingVisible) {
  testing::TempDir dir("fail");
  TileStore store = TileStore::create(dir.path, small_map());
  drive(store, 4, 30);
  const auto old = snapshot(dir.path, 4);
  // The third tile cannot be written (its new file's name is taken by a folder: like a full disk).
  fs::create_directories(dir.path / "tiles" / generation_tile_name({2, 0}, 2) / "x");
  try {
    drive(store, 4, 60);
    FAIL() << "expected the commit to fail";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(generation_tile_name({2, 0}, 2)), std::string::npos) << e.what();
  }
  EXPECT_EQ(snapshot(dir.path, 4), old);
  EXPECT_EQ(read_head(dir.path), 1);
  fs::remove_all(dir.path / "tiles" / generation_tile_name({2, 0}, 2));
  drive(store, 4, 60);
  EXPECT_EQ(snapshot(dir.path, 4), (std::vector<int>(4, 60)));
}

TEST(MapGenerations, ADriveFailingLateCommitsNothing) {
  testing::TempDir dir("late");
  TileStore store = TileStore::create(dir.path, small_map());
  drive(store, 2, 30);
  try {
    TileCache cache(store, TileCacheOptions{0, 1, true});
    for (int i = 0; i < 2; ++i) {
      std::fill(cache.require({i, 0}).occupancy.begin(), cache.require({i, 0}).occupancy.end(),
                std::uint8_t{80});
      cache.mark_dirty({i, 0});
      cache.end_scan();
      cache.end_scan();  // evicted: written back (staged)
    }
    EXPECT_GE(cache.stats().write_backs, 1u);
    throw InputError("the drive failed after its map update");
  } catch (const InputError&) {
  }
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{30, 30}));
  EXPECT_EQ(read_head(dir.path), 1);
  EXPECT_FALSE(MapLock::held_by_this_process(dir.path));
}

TEST(MapGenerations, ACommitKilledAtAnyPointLeavesTheOldOrTheNewGeneration) {
  testing::TempDir dir("kill");
  constexpr int kTiles = 12;
  const auto t0 = std::chrono::steady_clock::now();
  {
    TileStore store = TileStore::create(dir.path, small_map());
    drive(store, kTiles, 0);
  }
  // Kill points spread over the whole commit (and a bit past it: some trials see the new generation).
  const int commit_us = static_cast<int>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - t0).count());
  std::mt19937 rng(17);
  int old_seen = 0, new_seen = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const auto before = snapshot(dir.path, kTiles);
    const std::uint8_t value = static_cast<std::uint8_t>(1 + trial);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      try {
        TileStore s = TileStore::open(dir.path);
        drive(s, kTiles, value);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    std::this_thread::sleep_for(
        std::chrono::microseconds(std::uniform_int_distribution<int>(0, 2 * commit_us + 2000)(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_FALSE(WIFEXITED(status) && WEXITSTATUS(status) != 0) << "the child's commit failed";
    const auto after = snapshot(dir.path, kTiles);
    if (after == before) {
      ++old_seen;
    } else {
      EXPECT_EQ(after, std::vector<int>(kTiles, value)) << "trial " << trial << ": a mix of generations";
      ++new_seen;
    }
  }
  // The lock died with the child: a new writer gets it at once.
  TileStore s = TileStore::open(dir.path);
  drive(s, kTiles, 100);
  EXPECT_EQ(snapshot(dir.path, kTiles), std::vector<int>(kTiles, 100));
  std::printf("killed commits: %d left the old generation, %d the new one\n", old_seen, new_seen);
}

TEST(MapGenerations, RollbackMakesANewHeadWithAnOlderGenerationsTiles) {
  testing::TempDir dir("rollback");
  TileStore store = TileStore::create(dir.path, small_map());
  drive(store, 2, 20);  // 1
  drive(store, 2, 40);  // 2
  drive(store, 2, 90);  // 3: a bad drive
  EXPECT_EQ(rollback_map(dir.path, std::nullopt), 4);
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{40, 40}));
  EXPECT_EQ(rollback_map(dir.path, std::nullopt), 5);  // walks further back
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{20, 20}));
  EXPECT_EQ(rollback_map(dir.path, 3), 6);  // or to a given one: nothing was deleted
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{90, 90}));
  EXPECT_EQ(rollback_map(dir.path, 0), 7);
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{-1, -1}));
  EXPECT_THROW(rollback_map(dir.path, 7), OptionsError);
  const auto log = list_generations(dir.path);
  EXPECT_EQ(log.back().mode, "rollback");
  EXPECT_EQ(log.back().rollback_of, 6);
  // A drive after a rollback builds on the rolled-back tiles.
  TileStore s = TileStore::open(dir.path);
  drive(s, 1, 55);
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{55, -1}));
}

TEST(MapGenerations, ADriveRunAgainOnAnOlderGenerationIsBasedOnIt) {
  testing::TempDir dir("update_from");
  TileStore store = TileStore::create(dir.path, small_map());
  drive(store, 2, 20);  // 1
  drive(store, 1, 40);  // 2: tile (0,0) only
  // Generation 1 again, as if drive 2 had not happened: a new generation 3 with parent 1.
  TileStore again = TileStore::open_to_update_from(dir.path, 1);
  EXPECT_TRUE(again.reads_older_generation());
  EXPECT_EQ(again.load({0, 0})->occupancy[0], 20);
  {
    TileCache cache(again, {});
    cache.set_commit_info({"day2 again", "all"});
    Tile& t = cache.require({1, 0});
    std::fill(t.occupancy.begin(), t.occupancy.end(), std::uint8_t{60});
    cache.mark_dirty({1, 0});
    cache.flush();
    EXPECT_EQ(cache.generation(), 3);
  }
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{20, 60}));  // drive 2's (0,0) is not in it
  EXPECT_EQ(list_generations(dir.path).back().parent, 1);
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{20, 60}));
  EXPECT_EQ(TileStore::open(dir.path, 2).load({0, 0})->occupancy[0], 40);  // generation 2 is kept
  // A generation that does not exist (above HEAD, or negative) is refused.
  EXPECT_THROW(TileStore::open(dir.path, 4), InputError);
  EXPECT_THROW(TileStore::open_to_update_from(dir.path, 7), InputError);
  EXPECT_THROW(TileStore::open(dir.path, -1), InputError);
}

TEST(MapGenerations, PruneKeepsEveryFileAKeptGenerationUses) {
  testing::TempDir dir("prune");
  TileStore store = TileStore::create(dir.path, small_map());
  Tile t = Tile::unknown({5, 0}, kSide);
  store.save(t);        // generation 0 has tile_5_0.png, which every later generation shares
  drive(store, 3, 10);  // 1
  drive(store, 1, 20);  // 2: tile 0 only
  drive(store, 1, 30);  // 3: tile 0 only
  // An orphan of an uncommitted generation (a crash before HEAD).
  std::ofstream(dir.path / "tiles" / generation_tile_name({0, 0}, 4)) << "partial";
  const auto g2 = TileStore::open(dir.path, 2);
  const auto expected = snapshot(dir.path, 3);
  const PruneStats s = prune_map(dir.path, 2);
  EXPECT_EQ(s.generations_removed, 2u);  // 0 and 1
  EXPECT_FALSE(fs::exists(dir.path / "tiles" / generation_tile_name({0, 0}, 1)));
  EXPECT_FALSE(fs::exists(dir.path / "tiles" / generation_tile_name({0, 0}, 4)));
  EXPECT_TRUE(fs::exists(dir.path / "tiles" / generation_tile_name({1, 0}, 1)));  // used by 2 and 3
  EXPECT_TRUE(fs::exists(dir.path / "tiles" / "tile_5_0.png"));
  EXPECT_EQ(snapshot(dir.path, 3), expected);
  EXPECT_EQ(TileStore::open(dir.path, 2).load({0, 0})->occupancy[0], 20);
  EXPECT_THROW(TileStore::open(dir.path, 1), InputError);
  const auto log = list_generations(dir.path);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log.front().generation, 2);
  EXPECT_THROW(rollback_map(dir.path, 1), InputError);
}

TEST(MapGenerations, CheckoutWritesAPlainMapFolder) {
  testing::TempDir dir("checkout");
  TileStore store = TileStore::create(dir.path / "map", small_map());
  drive(store, 2, 20);
  drive(store, 1, 70);
  checkout_map(dir.path / "map", 1, dir.path / "out");
  EXPECT_TRUE(fs::exists(dir.path / "out" / "tiles" / "tile_0_0.png"));
  EXPECT_FALSE(fs::exists(dir.path / "out" / "HEAD"));
  EXPECT_EQ(snapshot(dir.path / "out", 2), (std::vector<int>{20, 20}));
  EXPECT_THROW(checkout_map(dir.path / "map", 2, dir.path / "out"), OptionsError);  // not empty
}

TEST(MapGenerations, ASecondWriterIsRefusedAndReadersAreNotBlocked) {
  testing::TempDir dir("lock");
  {
    TileStore store = TileStore::create(dir.path, small_map());
    drive(store, 2, 20);
  }
  int to_parent[2], to_child[2];
  ASSERT_EQ(::pipe(to_parent), 0);
  ASSERT_EQ(::pipe(to_child), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {  // the first writer: holds the lock until told to commit
    int rc = 0;
    try {
      TileStore s = TileStore::open(dir.path);
      TileCache cache(s, {});
      std::fill(cache.require({0, 0}).occupancy.begin(), cache.require({0, 0}).occupancy.end(),
                std::uint8_t{77});
      cache.mark_dirty({0, 0});
      char c = 'r';
      if (::write(to_parent[1], &c, 1) != 1) rc = 4;
      if (::read(to_child[0], &c, 1) != 1) rc = 5;
      cache.flush();
    } catch (...) {
      rc = 3;
    }
    ::_exit(rc);
  }
  char c = 0;
  ASSERT_EQ(::read(to_parent[0], &c, 1), 1);
  TileStore second = TileStore::open(dir.path);
  try {
    TileCache cache(second, {});
    FAIL() << "a second writer was let in";
  } catch (const MapLockedError& e) {
    EXPECT_NE(std::string(e.what()).find(fmt::format("another process (pid {})", child)), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("--wait"), std::string::npos);
  }
  EXPECT_THROW(rollback_map(dir.path, 0), MapLockedError);
  EXPECT_THROW(prune_map(dir.path, 1), MapLockedError);
  // Readers read, and a read-only cache needs no lock.
  EXPECT_EQ(snapshot(dir.path, 2), (std::vector<int>{20, 20}));
  {
    TileCache reader(second, TileCacheOptions{20, 64, false});
    EXPECT_EQ(reader.require({0, 0}).occupancy[0], 20);
  }
  // A waiting writer gets the lock once the first one is done, and sees its update.
  std::thread release([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const char go = 'g';
    EXPECT_EQ(::write(to_child[1], &go, 1), 1);
  });
  {
    TileCache waiting(second, TileCacheOptions{20, 64, true, true});
    EXPECT_EQ(waiting.require({0, 0}).occupancy[0], 77);
  }
  release.join();
  int status = 0;
  ::waitpid(child, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  for (const int fd : {to_parent[0], to_parent[1], to_child[0], to_child[1]}) ::close(fd);
}

TEST(MapGenerations, ATileNameThatDoesNotRoundTripIsIgnored) {
  testing::TempDir dir("badname");
  TileStore store = TileStore::create(dir.path, small_map());
  store.save(Tile::unknown({50, 0}, kSide));
  fs::copy_file(dir.path / "tiles" / "tile_50_0.png", dir.path / "tiles" / "tile_050_0.png");
  fs::remove(dir.path / "tiles" / "tile_50_0.png");
  EXPECT_TRUE(store.list().empty());
  for (const TileKey k : store.list()) EXPECT_TRUE(store.load(k).has_value());
}

TEST(MapGenerations, HugeExportRegionIsRefusedBeforeAnyAllocation) {
  const TileGrid grid(TileGridOptions{30.0, 0.1});
  try {
    (void)checked_export_region(grid, {-1e9, -1e9}, {1e9, 1e9}, 1);
    FAIL() << "expected an OptionsError";
  } catch (const OptionsError& e) {
    EXPECT_NE(std::string(e.what()).find("GB"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)checked_export_region(grid, {0, 0}, {std::nan(""), 1}, 1), OptionsError);
  const CellRect r = checked_export_region(grid, {0, 0}, {30, 30}, 1);
  EXPECT_EQ(r.width(), 300);
}

}  // namespace
}  // namespace perennial::map
