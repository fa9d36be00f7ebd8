// The command line's usage errors, as a new user meets them: one line saying what is wrong, exit 64,
// nothing done before the check.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../map/test_map_dir.hpp"
#include "run_cli.hpp"

namespace perennial::testing {
namespace {

TEST(UsageCli, AMisspelledCommandIsUnknownAndTheNearestIsSuggested) {
  const auto r = run_cli("simulte --out /tmp/never");
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_NE(r.output.find("unknown command 'simulte'; did you mean 'simulate'?"), std::string::npos)
      << r.output;
  const auto far = run_cli("zzzzzz");
  EXPECT_EQ(far.exit_code, 64) << far.output;
  EXPECT_EQ(far.output.find("did you mean"), std::string::npos) << far.output;
}

TEST(UsageCli, ValuesAreCheckedBeforeAnyWork) {
  testing::TempDir tmp("usage");
  const std::filesystem::path out = tmp.path / "never";
  std::filesystem::remove_all(out);
  auto r = run_cli("simulate --out " + out.string() + " --days -3");
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_EQ(r.output.find("simulating"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // An unsigned seed is not wrapped: -1 is refused, not 18446744073709551615.
  r = run_cli("simulate --out " + out.string() + " --seed -1");
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_NE(r.output.find("'-1' is not a non-negative integer"), std::string::npos) << r.output;
  r = run_cli("experiment --seed -1 --out " + out.string());
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // A value out of its range names the flag the user typed (not the option's field in the library), before
  // any work or message.
  for (const std::string flag :
       {"--threshold 2", "--alpha -1", "--max-range 0.5", "--delta 101", "--update-every-m 0", "--poses 0"}) {
    r = run_cli("localize --map " + out.string() + " --dataset " + out.string() + " --out " + out.string() +
                " " + flag);
    EXPECT_EQ(r.exit_code, 64) << flag << ": " << r.output;
    EXPECT_EQ(r.output.rfind(flag.substr(0, flag.find(' ')) + ":", 0), 0u) << flag << ": " << r.output;
    EXPECT_EQ(r.output.find("localize:"), std::string::npos) << r.output;
  }
  r = run_cli("build-map --dataset " + out.string() + " --out " + out.string() + " --buffer 0");
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_EQ(r.output.rfind("--buffer:", 0), 0u) << r.output;
  EXPECT_FALSE(std::filesystem::exists(out));
  // Usage errors of the parser itself are 64 too; --help is not an error.
  EXPECT_EQ(run_cli("simulate").exit_code, 64);
  EXPECT_EQ(run_cli("simulate --help").exit_code, 0);
}

TEST(UsageCli, TheMapIsNamedTheSameWayOnEveryCommand) {
  // --map names the map folder everywhere; the commands whose subject is one map also take it first.
  testing::TempDir tmp("usage_map");
  const std::filesystem::path map = tmp.path / "map";
  std::filesystem::remove_all(map);
  std::filesystem::create_directories(map / "tiles");
  std::ofstream(map / "map.yaml") << "format: perennial-tiled-map\nversion: 1\n";
  const auto positional = run_cli("map log " + map.string());
  const auto named = run_cli("map log --map " + map.string());
  EXPECT_EQ(positional.exit_code, named.exit_code) << positional.output << named.output;
  EXPECT_EQ(positional.output, named.output);
  for (const std::string cmd :
       {"map info --help", "map export --help", "map log --help", "map checkout --help",
        "map rollback --help", "map prune --help", "mask from-geojson --help", "mask learn --help",
        "mask evaluate --help", "evaluate map --help", "localize --help", "build-map --help"}) {
    const auto r = run_cli(cmd);
    EXPECT_EQ(r.exit_code, 0) << cmd << r.output;
    EXPECT_NE(r.output.find("--map"), std::string::npos) << cmd << ": " << r.output;
  }
  std::filesystem::remove_all(map);
}

TEST(UsageCli, ThePosesFrameIsForCarmenPosesOnly) {
  const std::filesystem::path log =
      std::filesystem::path(PERENNIAL_SHARED_DATA_DIR) / "carmen" / "intel.clf.bz2";
  if (!std::filesystem::exists(log)) GTEST_SKIP() << "needs " << log;
  const auto r =
      run_cli("build-map --dataset " + log.string() + " --out /tmp/perennial_never --poses-frame robot");
  EXPECT_EQ(r.exit_code, 64) << r.output;
  EXPECT_NE(r.output.find("give --poses"), std::string::npos) << r.output;
  EXPECT_EQ(
      run_cli("build-map --dataset " + log.string() + " --out /tmp/perennial_never --poses-frame sensor")
          .exit_code,
      64);
}

}  // namespace
}  // namespace perennial::testing
