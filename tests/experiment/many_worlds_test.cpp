// The experiment over many worlds (issue 21): the per-world table from the day rows, and the command on
// two tiny worlds (the default and one generated lot) writes it.
#include "perennial/experiment/many_worlds.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "../cli/run_cli.hpp"
#include "../map/test_map_dir.hpp"

namespace perennial::experiment {
namespace {

CaseDay day(int c, int d, double lat, double lon, bool diverged = false) {
  CaseDay r;
  r.case_id = c;
  r.day = d;
  r.summary.lateral.std = lat;
  r.summary.longitudinal.std = lon;
  r.summary.diverged = diverged;
  return r;
}

TEST(ManyWorlds, TableRowsFromTheDays) {
  std::vector<CaseDay> rows;
  // Day 1 is left out of the std columns (it is the map's own day) but not of the diverged days.
  rows.push_back(day(3, 1, 0.50, 0.50, true));
  rows.push_back(day(3, 2, 0.020, 0.010));
  rows.push_back(day(3, 3, 0.030, 0.040));
  rows.push_back(day(4, 1, 0.010, 0.010));
  rows.push_back(day(4, 2, 0.010, 0.020));
  rows.push_back(day(4, 3, 0.025, 0.020));
  rows.back().mask_after = map::MaskEvaluation{};
  rows.back().mask_after->mask_cells = 10;
  rows.back().mask_after->mask_on_fixed = 7;
  const auto t = summarize_world("w", "a lot", rows, 0.03);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].case_id, 3);
  EXPECT_EQ(t[0].days, 2);
  EXPECT_NEAR(t[0].lat_mean, 0.025, 1e-12);
  EXPECT_NEAR(t[0].lon_worst, 0.040, 1e-12);
  EXPECT_EQ(t[0].worst_lon_day, 3);
  EXPECT_EQ(t[0].diverged_days, 1);
  EXPECT_FALSE(t[0].goal_met);          // diverged on day 1, 4 cm on day 3
  EXPECT_LT(t[0].mask_precision, 0.0);  // case 3 rows carry no mask here
  EXPECT_EQ(t[1].case_id, 4);
  EXPECT_TRUE(t[1].goal_met);
  EXPECT_NEAR(t[1].mask_precision, 0.7, 1e-12);
  EXPECT_EQ(t[1].lat_lower, 2);  // case 4 below case 3 on days 2 and 3 (lateral)
  EXPECT_EQ(t[1].lat_n, 2);
  EXPECT_EQ(t[1].lon_lower, 1);  // longitudinal: higher on day 2, lower on day 3
  EXPECT_EQ(t[1].lon_n, 2);
  EXPECT_NEAR(t[1].lat_p, 0.5, 1e-12);
  const std::string md = many_worlds_markdown(t);
  EXPECT_NE(md.find("| w | 4 | 1.8 / 2.5 (3) | 2.0 / 2.0 (2) | 0 | 0.70 / 0.00 (10 cells) | 2/2, 1/2"),
            std::string::npos)
      << md;
}

TEST(ManyWorlds, CommandRunsTheDefaultAndGeneratedLots) {
  testing::TempDir dir("many_worlds");
  const auto r = testing::run_cli(
      "experiment --worlds 1 --first-world-seed 5 --days 1 --cases 1,3 "
      "--route-length 60 --out " +
      dir.path.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("[world 2/2 lot-5]"), std::string::npos) << r.output;
  std::ifstream csv(dir.path / "many_worlds.csv");
  std::stringstream s;
  s << csv.rdbuf();
  const std::string text = s.str();
  EXPECT_EQ(text.rfind("world,world_name,case,", 0), 0u) << text;
  EXPECT_NE(text.find("\ndefault,"), std::string::npos) << text;
  EXPECT_NE(text.find("\nlot-5,\"generated lot 5"), std::string::npos) << text;
  EXPECT_TRUE(std::filesystem::exists(dir.path / "lot-5" / "world.yaml"));
  EXPECT_TRUE(std::filesystem::exists(dir.path / "many_worlds.md"));
  // --world and --worlds exclude each other; the many-worlds options need --worlds.
  EXPECT_NE(testing::run_cli("experiment --worlds 1 --world x.yaml --out " + dir.path.string()).exit_code, 0);
  EXPECT_NE(testing::run_cli("experiment --first-world-seed 3 --out " + dir.path.string()).exit_code, 0);
}

}  // namespace
}  // namespace perennial::experiment
