// The error statistics of a drive built as its rows come (SeriesSummary): summarize() of all the values,
// bit for bit, while holding a block of them at most.
#include "perennial/evaluation/series_summary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "perennial/evaluation/statistics.hpp"

namespace perennial::evaluation {
namespace {

void expect_bitwise_equal(const Summary& a, const Summary& b) {
  EXPECT_EQ(a.count, b.count);
  for (const auto& [x, y] :
       {std::pair{a.min, b.min}, {a.max, b.max}, {a.mean, b.mean}, {a.std, b.std}, {a.rms, b.rms}}) {
    EXPECT_EQ(x, y);
    EXPECT_EQ(std::signbit(x), std::signbit(y));
  }
}

TEST(SeriesSummary, EqualsSummarizeBitForBitAndHoldsABlockAtMost) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> error(0.03, 0.2);
  std::vector<double> all;
  SeriesSummary s;
  std::size_t most = 0;
  for (std::size_t i = 0; i < 5 * SeriesSummary::kBlock + 123; ++i) {
    const double v = 1.6e9 * (i == 17) + error(rng);  // a large value: the two-pass std matters
    all.push_back(v);
    s.add(v);
    most = std::max(most, s.values_in_memory());
  }
  EXPECT_LE(most, SeriesSummary::kBlock);
  expect_bitwise_equal(s.summarize(), summarize(all));
  expect_bitwise_equal(s.summarize(Deviation::kSample), summarize(all, Deviation::kSample));
  s.add(0.5);  // still adds after a summary
  all.push_back(0.5);
  expect_bitwise_equal(s.summarize(), summarize(all));
}

TEST(SeriesSummary, SignedZerosAndEmptyAsSummarize) {
  for (const std::vector<double>& v :
       {std::vector<double>{}, {0.0}, {-0.0, 0.0, -0.0}, {0.0, -0.0}, {-0.0}}) {
    SeriesSummary s;
    for (const double x : v) s.add(x);
    expect_bitwise_equal(s.summarize(), summarize(v));
  }
}

}  // namespace
}  // namespace perennial::evaluation
