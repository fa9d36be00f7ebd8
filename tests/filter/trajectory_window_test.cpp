// A trajectory read in time order and forgotten behind (TrajectoryWindow): Trajectory's answers, bit for
// bit, for the times it holds; asking behind what it forgot is an error, not a silent clamp.
#include "perennial/filter/trajectory_window.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

TEST(TrajectoryWindow, AnswersAsTheWholeTrajectory) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<TimedPose> poses;
  std::vector<Eigen::Matrix3d> covariances;
  double t = 100.0;
  for (int i = 0; i < 500; ++i) {
    t += 0.01 + 0.03 * u(rng);
    poses.push_back({t, {u(rng) * 10, u(rng) * 10, (u(rng) - 0.5) * 6.2}});
    covariances.push_back(Eigen::Matrix3d::Identity() * u(rng));
  }
  const Trajectory whole(poses, covariances);
  TrajectoryWindow w;
  std::size_t next = 0, most = 0;
  for (double q = 99.0; q < t + 1.0; q += 0.0137) {
    while (!w.covers(q)) {
      if (next == poses.size()) {
        w.close();
        break;
      }
      w.push(poses[next], &covariances[next]);
      ++next;
    }
    for (const Extrapolation e : {Extrapolation::kNone, Extrapolation::kClamp}) {
      const auto a = whole.at(q, e), b = w.at(q, e);
      ASSERT_EQ(a.has_value(), b.has_value()) << q;
      if (a) {
        EXPECT_EQ(a->x, b->x);
        EXPECT_EQ(a->y, b->y);
        EXPECT_EQ(a->yaw, b->yaw);
      }
      const auto ca = whole.covariance_at(q, e), cb = w.covariance_at(q, e);
      ASSERT_EQ(ca.has_value(), cb.has_value()) << q;
      if (ca) {
        EXPECT_EQ(*ca, *cb);
      }
    }
    w.forget_before(q);
    most = std::max(most, w.size());
  }
  EXPECT_EQ(w.pushed(), poses.size());
  EXPECT_LE(most, 3u);
  EXPECT_THROW((void)w.at(50.0), std::logic_error);  // forgotten
}

TEST(TrajectoryWindow, RefusesWhatTrajectoryRefuses) {
  TrajectoryWindow w;
  w.push({1.0, {}});
  EXPECT_THROW(w.push({1.0, {}}), InputError);
  EXPECT_THROW(w.push({2.0, {std::nan(""), 0.0, 0.0}}), InputError);
  const Eigen::Matrix3d P = Eigen::Matrix3d::Identity();
  EXPECT_THROW(w.push({3.0, {}}, &P), InputError);  // a covariance after poses without
}

}  // namespace
}  // namespace perennial::filter
