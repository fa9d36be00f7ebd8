// perennial mask learn / evaluate on a short simulated campaign: the mask is learned with no human input,
// a day is never counted twice, and bad arguments give one clear line.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "../map/test_map_dir.hpp"
#include "perennial/map/tile_store.hpp"
#include "run_cli.hpp"

namespace perennial {
namespace {

namespace fs = std::filesystem;

TEST(MaskCli, LearnsAMaskFromThreeShortDaysAndEvaluatesIt) {
  if (std::getenv("PERENNIAL_SANITIZED"))
    GTEST_SKIP() << "simulates and decodes three days: too slow under ASan";
  testing::TempDir dir("mask_cli");
  const fs::path sim = dir.path / "sim", map_dir = dir.path / "map";
  auto r = testing::run_cli("simulate --out " + sim.string() + " --days 3 --route-length 80");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = testing::run_cli("build-map --dataset " + (sim / "day-01").string() + " --out " + map_dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string days = (sim / "day-01").string() + " " + (sim / "day-02").string();
  r = testing::run_cli("mask learn " + map_dir.string() + " " + days);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Two days are fewer than min_days_observed (3): nothing can be fixed yet.
  EXPECT_NE(r.output.find("2 days learned"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(" 0 fixed"), std::string::npos) << r.output;
  // The third day, with the first again: the first is skipped, learning continues from the statistics.
  r = testing::run_cli("mask learn " + map_dir.string() + " " + (sim / "day-01").string() + " " +
                       (sim / "day-03").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("already learned"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("3 days learned"), std::string::npos) << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(, (\d+) fixed, in (\d+) mask tiles)")))
      << r.output;
  EXPECT_GT(std::stoul(m[1]), 100u) << r.output;
  EXPECT_GT(std::stoul(m[2]), 0u);
  EXPECT_TRUE(fs::exists(map_dir / "stationarity" / "stationarity.yaml"));
  EXPECT_FALSE(map::TileStore::open(map_dir).list().empty());

  r = testing::run_cli("mask evaluate " + map_dir.string() + " --truth " + sim.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(
      std::regex_search(r.output, m, std::regex(R"(precision ([0-9.]+) .*recall ([0-9.]+) of (\d+))")))
      << r.output;
  // Walls, trunks and posts seen on three days: most of what is learned lies on them (a loose bound: the
  // three short days are the only evidence).
  EXPECT_GT(std::stod(m[1]), 0.5) << r.output;
  EXPECT_GT(std::stod(m[2]), 0.1) << r.output;
  EXPECT_GT(std::stoul(m[3]), 0u) << r.output;
}

TEST(MaskCli, OneTrajectoryPerDayOrAClearError) {
  testing::TempDir dir("mask_cli_args");
  const fs::path day = dir.path / "day";
  fs::create_directories(day);
  map::TileStore::create(dir.path / "map", map::MapMetadata{});
  const fs::path tum = dir.path / "t.tum";
  std::ofstream(tum) << "0 0 0 0 0 0 0 1\n";
  const auto r = testing::run_cli("mask learn " + (dir.path / "map").string() + " " + day.string() + " " +
                                  day.string() + " --trajectory " + tum.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("1 --trajectory for 2 days"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
}

}  // namespace
}  // namespace perennial
