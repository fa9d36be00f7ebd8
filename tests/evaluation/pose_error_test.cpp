#include "perennial/evaluation/pose_error.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace perennial::evaluation {
namespace {

constexpr double kNorth = std::numbers::pi / 2;

TEST(EvalPoseError, AheadOfACarHeadingNorthIsPositiveLongitudinal) {
  const PoseError e = pose_error(Pose2{3.0, 4.10, kNorth}, Pose2{3.0, 4.0, kNorth});
  EXPECT_NEAR(e.longitudinal, 0.10, 1e-12);
  EXPECT_NEAR(e.lateral, 0.0, 1e-12);
  EXPECT_NEAR(e.yaw, 0.0, 1e-12);
}

TEST(EvalPoseError, WestOfACarHeadingNorthIsPositiveLateral) {
  const PoseError e = pose_error(Pose2{2.90, 4.0, kNorth}, Pose2{3.0, 4.0, kNorth});
  EXPECT_NEAR(e.longitudinal, 0.0, 1e-12);
  EXPECT_NEAR(e.lateral, 0.10, 1e-12);
}

TEST(EvalPoseError, UsesTheTrueHeadingNotTheEstimatedOne) {
  // Estimate 1 m east of a car heading east, with a 90 deg yaw error: still pure longitudinal.
  const PoseError e = pose_error(Pose2{1.0, 0.0, kNorth}, Pose2{0.0, 0.0, 0.0});
  EXPECT_NEAR(e.longitudinal, 1.0, 1e-12);
  EXPECT_NEAR(e.lateral, 0.0, 1e-12);
  EXPECT_NEAR(e.yaw, kNorth, 1e-12);
  EXPECT_NEAR(pose_error(Pose2{0, 0, -3.1}, Pose2{0, 0, 3.1}).yaw, 2.0 * std::numbers::pi - 6.2, 1e-12);
}

TEST(EvalPoseError, ComparesTrajectoriesAtTheEstimateStamps) {
  const filter::Trajectory truth(
      std::vector<filter::TimedPose>{{0.0, {0.0, 0.0, 0.0}}, {1.0, {1.0, 0.0, 0.0}}});
  const filter::Trajectory estimate(
      std::vector<filter::TimedPose>{{0.5, {0.6, 0.2, 0.0}}, {2.0, {2.0, 0.0, 0.0}}});
  const TrajectoryErrors errors = compare_to_truth(estimate, truth);
  ASSERT_EQ(errors.errors.size(), 1u);
  EXPECT_EQ(errors.outside_truth, 1u);
  EXPECT_NEAR(errors.longitudinal()[0], 0.1, 1e-12);
  EXPECT_NEAR(errors.lateral()[0], 0.2, 1e-12);
}

}  // namespace
}  // namespace perennial::evaluation
