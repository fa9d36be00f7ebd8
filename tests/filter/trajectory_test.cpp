#include "perennial/filter/trajectory.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

TEST(Trajectory, InterpolatesPositionLinearlyAndYawOnTheShortestArc) {
  const Trajectory t(std::vector<TimedPose>{{0.0, {0.0, 0.0, 3.0}}, {2.0, {2.0, -4.0, -3.0}}});
  const auto p = t.at(0.5);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x, 0.5, 1e-12);
  EXPECT_NEAR(p->y, -1.0, 1e-12);
  // From 3.0 to -3.0 the short way crosses pi: a quarter of 2*pi - 6.
  EXPECT_NEAR(p->yaw, normalize_angle(3.0 + 0.25 * (2.0 * std::numbers::pi - 6.0)), 1e-12);
  EXPECT_NEAR(t.at(2.0)->x, 2.0, 1e-12);
}

TEST(Trajectory, OutsideTheRangeIsNulloptOrClamped) {
  const Trajectory t(std::vector<TimedPose>{{1.0, {1.0, 0.0, 0.0}}, {2.0, {2.0, 0.0, 0.0}}});
  EXPECT_FALSE(t.at(0.5));
  EXPECT_FALSE(t.at(2.5));
  EXPECT_NEAR(t.at(0.5, Extrapolation::kClamp)->x, 1.0, 1e-12);
  EXPECT_NEAR(t.at(2.5, Extrapolation::kClamp)->x, 2.0, 1e-12);
  EXPECT_FALSE(Trajectory().at(1.0, Extrapolation::kClamp));
}

TEST(Trajectory, CovarianceIsInterpolatedToo) {
  const Trajectory t(std::vector<TimedPose>{{0.0, {}}, {1.0, {}}},
                     {Eigen::Matrix3d::Identity(), 3.0 * Eigen::Matrix3d::Identity()});
  EXPECT_NEAR((*t.covariance_at(0.25))(1, 1), 1.5, 1e-12);
  EXPECT_FALSE(Trajectory(std::vector<TimedPose>{{0.0, {}}}).covariance_at(0.0));
}

TEST(Trajectory, FindsTheNearestPoseWithinTolerance) {
  const Trajectory t(std::vector<TimedPose>{{1.0, {}}, {2.0, {}}, {3.0, {}}});
  EXPECT_EQ(t.find(2.0004, 1e-3), 1u);
  EXPECT_EQ(t.find(2.9996, 1e-3), 2u);
  EXPECT_FALSE(t.find(2.5, 1e-3));
}

TEST(Trajectory, ConstructorRejectsUnsortedStamps) {
  EXPECT_THROW((void)Trajectory(std::vector<TimedPose>{{1.0, {}}, {1.0, {}}}), InputError);
  EXPECT_THROW((void)Trajectory(std::vector<TimedPose>{{1.0, {}}, {0.5, {}}}), InputError);
}

TEST(Trajectory, BuildSortsDropsDuplicatesAndReportsGaps) {
  const std::vector<TimedPose> rows{{2.0, {2, 0, 0}}, {1.0, {1, 0, 0}},   {3.0, {3, 0, 0}},
                                    {2.0, {9, 9, 0}}, {10.0, {10, 0, 0}}, {0.5, {0.5, 0, 0}}};
  TrajectoryBuildOptions options;
  options.gap_threshold_s = 2.0;
  const BuiltTrajectory built = build_trajectory(rows, options);
  EXPECT_EQ(built.report.input_rows, 6u);
  EXPECT_EQ(built.report.out_of_order, 3u);  // 1.0 after 2.0, 2.0 after 3.0, 0.5 after 10.0
  EXPECT_EQ(built.report.duplicates, 1u);
  EXPECT_EQ(built.report.kept, 5u);
  ASSERT_EQ(built.report.gaps.size(), 1u);
  EXPECT_NEAR(built.report.gaps[0].start, 3.0, 1e-12);
  EXPECT_NEAR(built.report.gaps[0].end, 10.0, 1e-12);
  const Trajectory& t = built.trajectory;
  ASSERT_EQ(t.size(), 5u);
  EXPECT_NEAR(t[0].stamp, 0.5, 1e-12);
  EXPECT_NEAR(t[2].pose.x, 2.0, 1e-12);  // the first row of a duplicate stamp is kept
}

TEST(Trajectory, BuildRejectsMixedCovariancesAndNonFiniteRows) {
  std::vector<TrajectoryRow> mixed{{0.0, {}, Eigen::Matrix3d::Identity()}, {1.0, {}, std::nullopt}};
  EXPECT_THROW((void)build_trajectory(mixed), InputError);
  std::vector<TrajectoryRow> nan{{0.0, {std::nan(""), 0, 0}, std::nullopt}};
  EXPECT_THROW((void)build_trajectory(nan), InputError);
}

}  // namespace
}  // namespace perennial::filter
