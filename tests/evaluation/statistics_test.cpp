#include "perennial/evaluation/statistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace perennial::evaluation {
namespace {

TEST(EvalStatistics, SummaryOfAKnownSeries) {
  const std::vector<double> v{2, 4, 4, 4, 5, 5, 7, 9};
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 8u);
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, 2.0, 1e-12);  // population
  EXPECT_NEAR(summarize(v, Deviation::kSample).std, std::sqrt(32.0 / 7.0), 1e-12);
  EXPECT_NEAR(s.rms, std::sqrt(232.0 / 8.0), 1e-12);
}

TEST(EvalStatistics, EmptyAndSingleSeries) {
  EXPECT_EQ(summarize({}).count, 0u);
  const std::vector<double> one{3.5};
  const Summary s = summarize(one, Deviation::kSample);
  EXPECT_DOUBLE_EQ(s.mean, 3.5);
  EXPECT_DOUBLE_EQ(s.std, 0.0);
}

TEST(EvalStatistics, LargeOffsetKeepsPrecision) {
  const std::vector<double> v{1e9 + 1.0, 1e9 + 2.0, 1e9 + 3.0};
  EXPECT_NEAR(summarize(v).std, std::sqrt(2.0 / 3.0), 1e-6);
}

}  // namespace
}  // namespace perennial::evaluation
