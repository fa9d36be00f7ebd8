#include "perennial/matching/matching_index.hpp"

#include <gtest/gtest.h>

#include <random>

namespace perennial::matching {
namespace {

using map::SubMap;
using map::TileGrid;

SubMap small_map() {
  SubMap m(TileGrid(), map::CellIndex{0, 0}, 10, 10);
  m.set(2, 3, 100, false);
  m.set(5, 5, 0, true);
  m.set(7, 1, 75, false);
  return m;
}

const std::vector<Point2f> kPoints = {{0.25f, 0.35f}, {0.55f, 0.55f}, {0.75f, 0.15f}, {-1.0f, 0.0f}};

TEST(MatchingIndex, HandComputedUnmaskedValue) {
  // f = +1 (occ 100), -1 (occ 0), 0.25 (occ 75), 0 (outside: unknown); alpha = 0 puts all four in N_a.
  const auto r = matching_index_reference(small_map(), kPoints, Pose2{}, 0.0);
  EXPECT_DOUBLE_EQ(r.index, 0.5 + 0.25 / 8.0);
  EXPECT_EQ(r.n_a, 4);
  EXPECT_EQ(r.n_b, 0);
  EXPECT_EQ(r.n_outside, 1);
}

TEST(MatchingIndex, HandComputedMaskedValue) {
  // alpha = 2: N_a = 3 (sum 1.25), N_b = 1 (sum -1): 0.5 + (1.25 - 2) / (2 (3 + 2)) = 0.425.
  const auto r = matching_index_reference(small_map(), kPoints, Pose2{}, 2.0);
  EXPECT_DOUBLE_EQ(r.index, 0.425);
  EXPECT_EQ(r.n_a, 3);
  EXPECT_EQ(r.n_b, 1);
}

TEST(MatchingIndex, BoundsOfTheIndex) {
  SubMap occupied(TileGrid(), map::CellIndex{0, 0}, 10, 10);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) occupied.set(x, y, 100, false);
  const std::vector<Point2f> inside = {{0.5f, 0.5f}, {0.2f, 0.8f}};
  EXPECT_DOUBLE_EQ(matching_index_reference(occupied, inside, Pose2{}, 0.0).index, 1.0);
  SubMap free(TileGrid(), map::CellIndex{0, 0}, 10, 10);
  for (int y = 0; y < 10; ++y)
    for (int x = 0; x < 10; ++x) free.set(x, y, 0, false);
  EXPECT_DOUBLE_EQ(matching_index_reference(free, inside, Pose2{}, 0.0).index, 0.0);
  EXPECT_DOUBLE_EQ(matching_index_reference(free, {}, Pose2{}, 0.0).index, 0.5);
}

TEST(MatchingIndex, FastEvaluatorMatchesTheHandComputedValues) {
  const SubMap m = small_map();
  for (double alpha : {0.0, 2.0}) {
    MatchingIndexEvaluator eval(m, alpha);
    eval.set_rotation(kPoints, 0.0);
    const auto fast = eval.evaluate(0, 0);
    const auto ref = matching_index_reference(m, kPoints, Pose2{}, alpha);
    EXPECT_DOUBLE_EQ(fast.index, ref.index);
    EXPECT_EQ(fast.n_b, ref.n_b);
    EXPECT_EQ(fast.n_outside, ref.n_outside);
  }
}

TEST(MatchingIndex, FastEvaluatorEqualsBruteForceReferenceOnRandomMapsAndPoses) {
  std::mt19937_64 rng(42);
  const TileGrid grid;
  SubMap m(grid, map::CellIndex{-250, 130}, 400, 380);
  std::uniform_int_distribution<int> occ(0, 100), coin(0, 9);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) m.set(x, y, static_cast<std::uint8_t>(occ(rng)), coin(rng) == 0);
  std::uniform_real_distribution<float> pt(-15.0f, 15.0f);
  std::vector<Point2f> points(3000);
  for (auto& p : points) p = {pt(rng), pt(rng)};
  std::uniform_int_distribution<int> cx(-250, 150), cy(130, 510);  // includes poses whose points fall outside
  std::uniform_real_distribution<double> yaw(-3.14, 3.14);
  int outside_cases = 0;
  for (double alpha : {0.0, 1.5, 4.0}) {
    MatchingIndexEvaluator eval(m, alpha);
    for (int r = 0; r < 20; ++r) {
      const double th = yaw(rng);
      eval.set_rotation(points, th);
      for (int k = 0; k < 10; ++k) {
        const int x = cx(rng), y = cy(rng);
        const auto fast = eval.evaluate(x, y);
        const auto ref = matching_index_reference(m, points, Pose2{x * 0.1, y * 0.1, th}, alpha);
        ASSERT_NEAR(fast.index, ref.index, 1e-12) << "alpha " << alpha << " pose " << x << "," << y << "," << th;
        ASSERT_EQ(fast.n_a, ref.n_a);
        ASSERT_EQ(fast.n_b, ref.n_b);
        ASSERT_EQ(fast.n_outside, ref.n_outside);
        outside_cases += ref.n_outside > 0;
      }
    }
  }
  EXPECT_GT(outside_cases, 10);  // the bounds-checked path was exercised too
}

TEST(MatchingIndex, TheTruePoseScoresHighestOnAMapOfTheScan) {
  // A map built from the scan itself: the true pose must beat shifted and rotated ones.
  const TileGrid grid;
  SubMap m(grid, map::CellIndex{-200, -200}, 400, 400);
  for (int y = 0; y < 400; ++y)
    for (int x = 0; x < 400; ++x) m.set(x, y, 20, false);
  std::vector<Point2f> points;
  for (int i = 0; i < 360; ++i) {
    const double a = i * 3.14159265 / 180.0, r = 8.0 + 4.0 * std::sin(3 * a);
    points.push_back({static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a))});
  }
  for (const auto& p : points) {
    const auto c = grid.cell_of({p.x, p.y});
    m.set(c.x + 200, c.y + 200, 100, false);
  }
  MatchingIndexEvaluator eval(m, 0.0);
  eval.set_rotation(points, 0.0);
  const double best = eval.evaluate(0, 0).index;
  EXPECT_GT(best, 0.95);
  EXPECT_LT(eval.evaluate(3, 0).index, best - 0.2);
  eval.set_rotation(points, 0.05);
  EXPECT_LT(eval.evaluate(0, 0).index, best - 0.2);
}

}  // namespace
}  // namespace perennial::matching
