#include "perennial/localization/scan_consistency.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::localization {
namespace {

/// An irregular scene in a car frame: a wall with a doorway, two posts and a parked car's side, sampled
/// every 5 cm (no period: a shifted copy does not fall on itself).
std::vector<Point2f> scene_points(const Pose2& car) {
  std::vector<Point2f> world;
  for (double x = -15.0; x <= 25.0; x += 0.05)
    if (x < 3.0 || x > 4.5) world.push_back({static_cast<float>(x), 6.0f});
  for (double a = 0.0; a < 2 * M_PI; a += 0.2) {
    world.push_back(
        {static_cast<float>(7.0 + 0.15 * std::cos(a)), static_cast<float>(-4.0 + 0.15 * std::sin(a))});
    world.push_back(
        {static_cast<float>(-3.0 + 0.1 * std::cos(a)), static_cast<float>(-2.5 + 0.1 * std::sin(a))});
  }
  for (double x = 10.0; x <= 14.6; x += 0.05) world.push_back({static_cast<float>(x), -3.0f});
  for (double y = -3.0; y >= -4.8; y -= 0.05) world.push_back({14.6f, static_cast<float>(y)});
  const Pose2 inv = car.inverse();
  std::vector<Point2f> out;
  for (const Point2f& p : world) {
    const Pose2 q = inv.compose(Pose2{p.x, p.y, 0.0});
    out.push_back({static_cast<float>(q.x), static_cast<float>(q.y)});
  }
  return out;
}

TEST(ScanFootprint, ScansOfOneSceneOverlapAtTheirTrueMotionAndNotAtAWrongOne) {
  const Pose2 a{0.0, 0.0, 0.0}, b{2.5, 0.1, 0.03};  // 0.5 s apart at 5 m/s
  ScanFootprint earlier;
  earlier.assign(scene_points(a));
  const std::vector<Point2f> later = scene_points(b);
  const Pose2 truth = a.inverse().compose(b);
  EXPECT_GT(earlier.overlap(later, truth), 0.99);
  // Placed a few centimetres off (what two matches carry): still on it.
  EXPECT_GT(earlier.overlap(later, {truth.x + 0.04, truth.y - 0.03, truth.yaw + 0.002}), 0.9);
  // The kidnapped case: the matches say the car stood still while it moved 2.5 m.
  EXPECT_LT(earlier.overlap(later, Pose2{}), 0.5);
}

TEST(ScanFootprint, OnlyPointsWithinTheEarlierScansReachCount) {
  ScanConsistencyOptions o;
  o.max_range_m = 10.0;
  ScanFootprint earlier(o);
  earlier.assign(std::vector<Point2f>{{9.0f, 9.0f}, {-3.0f, 2.0f}});
  earlier.assign(std::vector<Point2f>{{1.0f, 1.0f}, {2.0f, 0.0f}});  // the previous scan's cells are gone
  // One point on the earlier scan, one beyond its reach (new ground: not a disagreement).
  EXPECT_DOUBLE_EQ(earlier.overlap({{1.0f, 1.0f}, {30.0f, 0.0f}}, Pose2{}), 1.0);
  EXPECT_DOUBLE_EQ(earlier.overlap({{1.0f, 1.0f}, {5.0f, 5.0f}}, Pose2{}), 0.5);
  EXPECT_DOUBLE_EQ(earlier.overlap({{30.0f, 0.0f}}, Pose2{}), 0.0);
  EXPECT_DOUBLE_EQ(earlier.overlap({{9.0f, 9.0f}, {-3.0f, 2.0f}}, Pose2{}), 0.0);
  earlier.clear();
  EXPECT_TRUE(earlier.empty());
  EXPECT_DOUBLE_EQ(earlier.overlap({{1.0f, 1.0f}}, Pose2{}), 0.0);
  o.cell_m = 0.0;
  EXPECT_THROW(ScanFootprint{o}, OptionsError);
}

}  // namespace
}  // namespace perennial::localization
