// The likelihood field: exact distances to the nearest obstacle, the Gaussian of them, its gradient, and a
// match that recovers a known offset of a scan of a room, including on a map whose walls are doubled.
#include "perennial/matching/likelihood_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "perennial/core/error.hpp"
#include "perennial/map/sub_map.hpp"

namespace perennial::matching {
namespace {

constexpr double kRes = 0.05;

/// An empty (free, occupancy 0) sub-map of w x h cells at 0.05 m whose south-west corner is (0, 0).
map::SubMap free_map(int w, int h) {
  map::TileGridOptions g;
  g.resolution_m = kRes;
  map::SubMap m(map::TileGrid(g), {0, 0}, w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, 0, false);
  return m;
}

/// A 6 m x 4 m room (walls one cell thick) with a pillar, in a 8 m x 6 m map; `double_walls` adds a second
/// wall 2 cells inside the first on the south and west sides (the blur of a map built from jittery poses).
map::SubMap room(bool double_walls) {
  map::SubMap m = free_map(160, 120);
  const auto wall = [&](int x0, int y0, int x1, int y1) {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) m.set(x, y, 100, false);
  };
  wall(20, 20, 140, 20);    // south, y = 1.0 m
  wall(20, 100, 140, 100);  // north, y = 5.0 m
  wall(20, 20, 20, 100);    // west, x = 1.0 m
  wall(140, 20, 140, 100);  // east, x = 7.0 m
  wall(60, 50, 63, 53);     // a pillar near (3.1, 2.6)
  if (double_walls) {
    wall(22, 22, 138, 22);
    wall(22, 22, 22, 98);
  }
  return m;
}

/// Points on the room's walls and pillar as seen from `pose` (robot frame): every cell centre of an
/// obstacle within 8 m, thinned, with no occlusion (enough for a match test).
std::vector<Point2f> scan_of(const map::SubMap& m, const Pose2& pose) {
  std::vector<Point2f> pts;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (int y = 0; y < m.height(); y += 2)
    for (int x = 0; x < m.width(); x += 2) {
      if (m.occupancy(x, y) < 100) continue;
      const double wx = (x + 0.5) * kRes - pose.x, wy = (y + 0.5) * kRes - pose.y;
      if (std::hypot(wx, wy) > 8.0) continue;
      pts.push_back({static_cast<float>(c * wx + s * wy), static_cast<float>(-s * wx + c * wy)});
    }
  return pts;
}

TEST(LikelihoodField, DistancesAreExactAndTheFieldIsTheirGaussian) {
  map::SubMap m = free_map(40, 30);
  m.set(10, 10, 100, false);
  m.set(30, 20, 80, false);
  m.set(5, 25, 55, false);  // under the occupied threshold (60): not an obstacle
  LikelihoodFieldOptions o;
  o.sigma_m = 0.1;
  o.max_distance_m = 0.5;
  const LikelihoodField f(m, o);
  EXPECT_EQ(f.obstacles(), 2u);
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const double d = std::min(std::min(std::hypot(x - 10, y - 10), std::hypot(x - 30, y - 20)) * kRes, 0.5);
      ASSERT_NEAR(f.distance_at(x, y), d, 1e-6) << x << "," << y;
      const double expect = d >= 0.5 ? 0.0 : std::exp(-d * d / (2 * 0.01));
      ASSERT_NEAR(f.at(x, y), expect, 1e-6) << x << "," << y;
    }
  // At a cell centre the sample is the cell's value; between centres, the gradient points to the obstacle.
  const auto at_obstacle = f.sample(10.5 * kRes, 10.5 * kRes);
  EXPECT_TRUE(at_obstacle.inside);
  EXPECT_NEAR(at_obstacle.value, 1.0, 1e-6);
  const auto east = f.sample(12.2 * kRes, 10.5 * kRes);
  EXPECT_LT(east.d_dx, 0.0);  // the value grows towards the obstacle (west)
  const auto north = f.sample(10.5 * kRes, 12.7 * kRes);
  EXPECT_LT(north.d_dy, 0.0);  // ... and south
  // Inside one bilinear patch the gradient is the field's exact derivative.
  const double x = 12.3 * kRes, y = 11.2 * kRes, h = 0.01 * kRes;
  const auto c = f.sample(x, y);
  EXPECT_NEAR(c.d_dx, (f.sample(x + h, y).value - f.sample(x - h, y).value) / (2 * h), 1e-6);
  EXPECT_NEAR(c.d_dy, (f.sample(x, y + h).value - f.sample(x, y - h).value) / (2 * h), 1e-6);
  EXPECT_FALSE(f.sample(-1.0, 0.5).inside);
  EXPECT_EQ(f.sample(-1.0, 0.5).value, 0.0);
  EXPECT_TRUE(f.covers({1.0, 0.75}, 0.7));
  EXPECT_FALSE(f.covers({1.0, 0.75}, 0.8));
}

TEST(LikelihoodField, RejectsBadOptions) {
  LikelihoodFieldOptions o;
  o.occupied_threshold = 50;  // unknown cells would be obstacles
  EXPECT_THROW(o.validate(), OptionsError);
  o = {};
  o.sigma_m = 0.0;
  EXPECT_THROW(o.validate(), OptionsError);
  LikelihoodMatcherOptions m;
  m.min_sigma_xy_m = 2.0;  // above the ceiling
  EXPECT_THROW(m.validate(), OptionsError);
}

TEST(LikelihoodMatch, RecoversAKnownOffsetOnSharpAndDoubledWalls) {
  const Pose2 truth{3.7, 3.1, 0.3};
  for (const bool doubled : {false, true}) {
    const map::SubMap m = room(doubled);
    const LikelihoodField f(m);
    const std::vector<Point2f> pts = scan_of(room(false), truth);  // the scan sees the real walls
    ASSERT_GT(pts.size(), 100u);
    std::mt19937_64 rng(7);
    const Eigen::Matrix3d P = Eigen::Vector3d(0.1 * 0.1, 0.1 * 0.1, 0.03 * 0.03).asDiagonal();
    int good = 0;
    for (int k = 0; k < 10; ++k) {
      // A prediction off by up to ~0.15 m and ~2.3 deg.
      const Pose2 predicted{truth.x + 0.15 * std::cos(k), truth.y + 0.15 * std::sin(k),
                            truth.yaw + 0.04 * std::sin(3 * k)};
      const MatchResult r = match_likelihood_field(f, pts, predicted, P, LikelihoodMatcherOptions{}, rng);
      EXPECT_TRUE(r.accepted) << doubled << " " << k << " score " << r.score;
      const double e = std::hypot(r.pose.x - truth.x, r.pose.y - truth.y);
      const double eyaw = std::abs(normalize_angle(r.pose.yaw - truth.yaw));
      // Sharp walls: within a fifth of a cell. Doubled walls pull the fit by at most about one cell.
      if (e < (doubled ? 0.06 : 0.01) && eyaw < (doubled ? 0.01 : 0.002)) ++good;
      EXPECT_GT(r.covariance(0, 0), 0.0);
      EXPECT_GE(std::sqrt(r.covariance(0, 0)), LikelihoodMatcherOptions{}.min_sigma_xy_result_m - 1e-12);
    }
    EXPECT_EQ(good, 10) << (doubled ? "doubled walls" : "sharp walls");
  }
}

TEST(LikelihoodMatch, AScanOfSomewhereElseIsRejected) {
  const map::SubMap m = room(false);
  const LikelihoodField f(m);
  // Points on a circle of 2.5 m around the robot: no wall of the room is there.
  std::vector<Point2f> pts;
  for (int i = 0; i < 180; ++i)
    pts.push_back(
        {static_cast<float>(0.6 * std::cos(i * 0.0349)), static_cast<float>(0.6 * std::sin(i * 0.0349))});
  std::mt19937_64 rng(3);
  const Eigen::Matrix3d P = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.01 * 0.01).asDiagonal();
  const MatchResult r = match_likelihood_field(f, pts, {4.0, 3.0, 0.0}, P, LikelihoodMatcherOptions{}, rng);
  EXPECT_FALSE(r.accepted) << r.score;
  EXPECT_LT(r.score, LikelihoodMatcherOptions{}.acceptance_score);
}

}  // namespace
}  // namespace perennial::matching
