// localize: every option acts on the inputs and matcher it is given with, or is refused naming why. The
// eq. 1 options (--threshold, --poses, --alpha, --max-points) with the likelihood matcher, the likelihood
// options (--field-sigma, --field-threshold) with eq. 1: refused before any input is read.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../map/test_map_dir.hpp"
#include "run_cli.hpp"

namespace perennial {
namespace {

namespace fs = std::filesystem;

testing::CliResult localize(const std::string& dataset, const std::string& options) {
  testing::TempDir tmp("localize_options");
  const fs::path dir = tmp.path / "run";
  return testing::run_cli("localize --map " + (dir / "nomap").string() + " --dataset " + dataset + " --out " +
                          (dir / "run").string() + " --initial-pose 0,0,0@0 " + options);
}

struct Input {
  std::string dataset;
  std::string matcher;  ///< --matcher ... or nothing (the input's default)
};

TEST(LocalizeOptionsCli, Eq1OptionsAreRefusedWithTheLikelihoodMatcher) {
  if (!fs::exists(PERENNIAL_CLI_PATH)) GTEST_SKIP() << "CLI not built: " << PERENNIAL_CLI_PATH;
  // A CARMEN log takes the likelihood matcher by default; a day folder when asked.
  for (const Input& in : {Input{"log.clf", ""}, Input{"day", "--matcher likelihood"}})
    for (const std::string option : {"--threshold 0.2", "--poses 100", "--alpha 2", "--max-points 100"}) {
      const auto r = localize(in.dataset, option + " " + in.matcher);
      const std::string name = option.substr(0, option.find(' '));
      EXPECT_NE(r.exit_code, 0) << in.dataset << " " << option << ": " << r.output;
      EXPECT_NE(r.output.find(name + " acts on the eq. 1 (--matcher index) matcher only"), std::string::npos)
          << in.dataset << " " << option << ": " << r.output;
    }
}

TEST(LocalizeOptionsCli, TheLikelihoodOptionsAreRefusedWithEq1) {
  if (!fs::exists(PERENNIAL_CLI_PATH)) GTEST_SKIP() << "CLI not built: " << PERENNIAL_CLI_PATH;
  // A day folder takes eq. 1 by default; a CARMEN log when asked.
  for (const Input& in : {Input{"day", ""}, Input{"log.clf", "--matcher index"}})
    for (const std::string option : {"--field-sigma 0.1", "--field-threshold 0.1"}) {
      const auto r = localize(in.dataset, option + " " + in.matcher);
      const std::string name = option.substr(0, option.find(' '));
      EXPECT_NE(r.exit_code, 0) << in.dataset << " " << option << ": " << r.output;
      EXPECT_NE(r.output.find(name + " acts on the likelihood (--matcher likelihood) matcher only"),
                std::string::npos)
          << in.dataset << " " << option << ": " << r.output;
    }
  // Given with its own matcher, the option passes the check (the run then stops at the missing input).
  const auto r = localize("day", "--matcher likelihood --field-sigma 0.1");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.output.find("acts on the"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("neither a day folder"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace perennial
