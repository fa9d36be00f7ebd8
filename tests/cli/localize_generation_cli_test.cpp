// localize says which map it reads and that it updates it in place, and a drive can be run again on the
// generation it had (--generation N) without copying folders: the same input on the same base gives the
// same trajectory and the same tiles.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../map/test_map_dir.hpp"
#include "perennial/map/tile_store.hpp"
#include "simulated_truth_map.hpp"

namespace perennial {
namespace {

namespace fs = std::filesystem;

std::string read_all(const fs::path& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(LocalizeGenerationCli, ADriveRunAgainOnItsGenerationGivesTheSameResult) {
  testing::TempDir dir("localize_generation");
  testing::simulate_with_truth_map(dir.path, 2, 120, false);
  const fs::path map = dir.path / "map", day = dir.path / "sim" / "day-02";
  const std::int64_t base = map::TileStore::open(map).generation();
  const std::string common = "localize --map " + map.string() + " --dataset " + day.string();

  const auto first = testing::run_cli(common + " --update all --out " + (dir.path / "run1").string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_NE(first.output.find("the map is updated in place (--update all)"), std::string::npos)
      << first.output;
  EXPECT_NE(
      first.output.find(fmt::format("map: generation {} committed (based on generation {})", base + 1, base)),
      std::string::npos)
      << first.output;

  const auto again = testing::run_cli(common + " --update all --generation " + std::to_string(base) +
                                      " --out " + (dir.path / "run2").string());
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find(fmt::format("(generation {})", base)), std::string::npos) << again.output;
  EXPECT_NE(
      again.output.find(fmt::format("map: generation {} committed (based on generation {})", base + 2, base)),
      std::string::npos)
      << again.output;
  EXPECT_EQ(read_all(dir.path / "run1" / "trajectory.tum"), read_all(dir.path / "run2" / "trajectory.tum"));
  const map::TileStore g1 = map::TileStore::open(map, base + 1), g2 = map::TileStore::open(map, base + 2);
  ASSERT_EQ(g1.list(), g2.list());
  for (const map::TileKey k : g1.list())
    EXPECT_EQ(g1.load(k)->occupancy, g2.load(k)->occupancy) << k.x << "," << k.y;

  const auto read_only = testing::run_cli("-v " + common + " --update none --generation " +
                                          std::to_string(base) + " --out " + (dir.path / "run3").string());
  ASSERT_EQ(read_only.exit_code, 0) << read_only.output;
  EXPECT_NE(read_only.output.find("read only (--update none)"), std::string::npos) << read_only.output;
  // -v shows the tiles paged in (and nothing of the kind without it).
  EXPECT_NE(read_only.output.find("paged in from"), std::string::npos) << read_only.output;
  EXPECT_EQ(first.output.find("paged in from"), std::string::npos) << first.output;
  EXPECT_EQ(map::TileStore::open(map).generation(), base + 2);

  const auto missing =
      testing::run_cli(common + " --update all --generation 99 --out " + (dir.path / "run4").string());
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("no generation 99"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace perennial
