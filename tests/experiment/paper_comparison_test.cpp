// The verdicts of the report say only what the days support: too few days, or an interval that covers
// both answers, gives "Cannot tell" and why.
#include <gtest/gtest.h>

#include <cmath>

#include "perennial/experiment/experiment.hpp"

namespace perennial::experiment {
namespace {

CaseDay day(int case_id, int d, double lat_std_cm, double lon_std_cm, double occupancy = 0.5,
            double max_error_m = 0.2) {
  CaseDay r;
  r.case_id = case_id;
  r.day = d;
  r.occupancy = occupancy;
  r.summary.lateral.std = lat_std_cm / 100.0;
  r.summary.longitudinal.std = lon_std_cm / 100.0;
  r.summary.max_abs_error_m = max_error_m;
  r.summary.diverged = max_error_m > 1.0;
  return r;
}

/// The finding that starts with `prefix`.
std::string finding(const std::vector<std::string>& all, const std::string& prefix) {
  for (const auto& f : all)
    if (f.rfind(prefix, 0) == 0) return f;
  ADD_FAILURE() << "no finding starting with " << prefix;
  return "";
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(PaperComparison, TwoDaysCannotTellAnything) {
  std::vector<CaseDay> rows;
  for (int c = 1; c <= 4; ++c)
    for (int d = 1; d <= 2; ++d) rows.push_back(day(c, d, 4.0 + 0.5 * d + 0.1 * c, 4.0));
  const auto f = compare_with_paper(rows, 1.0);
  EXPECT_TRUE(has(finding(f, "Case 1"), "Cannot tell: this run has no full day")) << finding(f, "Case 1");
  EXPECT_TRUE(has(finding(f, "Case 2"), "Cannot tell: a trend needs at least 5 tracked days, this run has 2"))
      << finding(f, "Case 2");
  EXPECT_TRUE(has(finding(f, "Case 3 (update"), "Cannot tell")) << finding(f, "Case 3 (update");
  EXPECT_TRUE(has(finding(f, "Case 3 against"), "Cannot tell")) << finding(f, "Case 3 against");
  EXPECT_TRUE(has(finding(f, "Case 4"), "Cannot tell: 2 day(s) both tracked")) << finding(f, "Case 4");
}

TEST(PaperComparison, SixDaysWorseOnTheMeanIsNotCalledAsGood) {
  // Case 4 higher on 4 of 6 days and worse on the mean (sign test p = 0.69): no verdict either way.
  std::vector<CaseDay> rows;
  const double d4[] = {+0.9, -0.3, +0.8, +0.6, -0.2, +0.7};
  for (int d = 1; d <= 6; ++d) {
    rows.push_back(day(3, d, 4.0, 4.0));
    rows.push_back(day(4, d, 4.0 + d4[d - 1], 4.0 + d4[d - 1]));
  }
  const std::string f = finding(compare_with_paper(rows, 1.0), "Case 4");
  EXPECT_FALSE(has(f, "Goal met")) << f;
  EXPECT_TRUE(has(f, "Cannot tell: no significant difference")) << f;
  EXPECT_TRUE(has(f, "p = 0.688")) << f;
}

TEST(PaperComparison, SixDaysAllWorseIsNotMet) {
  std::vector<CaseDay> rows;
  for (int d = 1; d <= 6; ++d) {
    rows.push_back(day(3, d, 4.0, 4.0));
    rows.push_back(day(4, d, 4.5, 4.0));
  }
  const std::string f = finding(compare_with_paper(rows, 1.0), "Case 4");
  EXPECT_TRUE(has(f, "Goal not met: case 4 is worse than case 3")) << f;
}

TEST(PaperComparison, SixCloseDaysMeetTheGoal) {
  std::vector<CaseDay> rows;
  const double d4[] = {+0.05, -0.04, +0.02, -0.03, +0.01, -0.02};
  for (int d = 1; d <= 6; ++d) {
    rows.push_back(day(3, d, 4.0 + 0.1 * d, 4.0));
    rows.push_back(day(4, d, 4.0 + 0.1 * d + d4[d - 1], 4.0 - d4[d - 1]));
  }
  const std::string f = finding(compare_with_paper(rows, 1.0), "Case 4");
  EXPECT_TRUE(has(f, "Goal met: case 4 at most 0.5 cm worse")) << f;
}

TEST(PaperComparison, TwentyThreeDaysTellGrowthFromFlat) {
  std::vector<CaseDay> rows;
  for (int d = 1; d <= 23; ++d) {
    const double noise = 0.2 * std::sin(1.7 * d);
    rows.push_back(day(2, d, 5.0 + 0.3 * (d - 1) + noise, 5.0 + 0.2 * (d - 1) + noise));
    rows.push_back(day(3, d, 5.0 + noise, 5.0 - noise));
  }
  const auto f = compare_with_paper(rows, 1.0);
  EXPECT_TRUE(has(finding(f, "Case 2"), "The growth reproduced")) << finding(f, "Case 2");
  EXPECT_TRUE(has(finding(f, "Case 3 (update"), "Flat: reproduced")) << finding(f, "Case 3 (update");
  EXPECT_TRUE(has(finding(f, "Case 3 against"), "The mask helps")) << finding(f, "Case 3 against");
}

TEST(PaperComparison, CaseOneNamesFullDaysAndNearDivergence) {
  std::vector<CaseDay> rows = {day(1, 1, 4, 4, 0.9, 1.4), day(1, 2, 4, 4, 0.5, 0.95),
                               day(1, 3, 4, 4, 0.9, 0.3)};
  const std::string f = finding(compare_with_paper(rows, 1.0), "Case 1");
  EXPECT_TRUE(has(f, "diverged on full days [1] of the full days [1, 3]")) << f;
  EXPECT_TRUE(has(f, "over half the 1.0 m divergence line on days [2] (worst 0.95 m)")) << f;
  EXPECT_TRUE(has(f, "Reproduced on 1 of the 2 full day(s)")) << f;
}

}  // namespace
}  // namespace perennial::experiment
