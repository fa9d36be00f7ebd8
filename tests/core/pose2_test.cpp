#include "perennial/core/pose2.hpp"

#include <gtest/gtest.h>

namespace perennial {
namespace {

TEST(Pose2, ComposeWithInverseIsIdentity) {
  const Pose2 T_map_car{3.0, -2.0, 2.5};
  const Pose2 identity = T_map_car.compose(T_map_car.inverse());
  EXPECT_NEAR(identity.x, 0.0, 1e-12);
  EXPECT_NEAR(identity.y, 0.0, 1e-12);
  EXPECT_NEAR(identity.yaw, 0.0, 1e-12);
}

TEST(Pose2, ApplyRotatesThenTranslates) {
  const Pose2 T{1.0, 2.0, std::numbers::pi / 2};
  const Vec2 p = T.apply({1.0, 0.0});
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 3.0, 1e-12);
}

TEST(Pose2, NormalizeAngleWrapsIntoHalfOpenInterval) {
  EXPECT_NEAR(normalize_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(normalize_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(normalize_angle(0.25 - 4 * std::numbers::pi), 0.25, 1e-12);
}

TEST(Pose2, InterpolateTakesTheShortestArc) {
  const Pose2 a{0, 0, 3.0}, b{2, 0, -3.0};
  const Pose2 m = interpolate(a, b, 0.5);
  EXPECT_NEAR(m.x, 1.0, 1e-12);
  EXPECT_NEAR(std::abs(m.yaw), std::numbers::pi, 1e-9);
}

}  // namespace
}  // namespace perennial
