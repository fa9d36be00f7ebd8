#include "perennial/filter/pose_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <random>

#include "perennial/core/error.hpp"
#include "perennial/filter/chi_square.hpp"

namespace perennial::filter {
namespace {

constexpr double kDt = 0.02;  // 50 Hz odometry

// Truth and odometry drawn from the filter's own motion model (true ds = k * ds_m + n_s, true
// dyaw = dyaw_m - b * dt + n_r, side slip n_lat, random walks on k and b), so a correct filter is
// consistent: its NEES follows a chi-square distribution.
struct Simulation {
  PoseFilterOptions options;
  std::mt19937 rng;
  Eigen::Matrix<double, 5, 1> truth;
  std::normal_distribution<double> normal{0.0, 1.0};

  Simulation(const PoseFilterOptions& o, unsigned seed) : options(o), rng(seed) {
    truth << 0.0, 0.0, 0.3, 1.0 + o.speed_scale_initial_sigma * normal(rng),
        o.gyro_bias_initial_sigma_rad_s * normal(rng);
  }
  double gauss(double variance) { return std::sqrt(variance) * normal(rng); }
  // Returns the measured increment of one step and moves the truth.
  Eigen::Vector2d step(double t) {
    const double ds_m = 3.0 * kDt;                        // 3 m/s
    const double dyaw_m = 0.3 * std::sin(0.2 * t) * kDt;  // weaving, turning both ways
    const double dist = std::abs(ds_m);
    const double ds = truth(3) * ds_m + gauss(options.distance_noise_m2_per_m * dist);
    const double dyaw =
        dyaw_m - truth(4) * kDt +
        gauss(options.yaw_noise_rad2_per_m * dist + options.yaw_noise_rad2_per_rad * std::abs(dyaw_m) +
              options.yaw_noise_rad2_per_s * kDt);
    const double lat = gauss(options.lateral_noise_m2_per_m * dist);
    const double mid = truth(2) + 0.5 * dyaw;
    truth(0) += ds * std::cos(mid) - lat * std::sin(mid);
    truth(1) += ds * std::sin(mid) + lat * std::cos(mid);
    truth(2) = normalize_angle(truth(2) + dyaw);
    truth(3) += gauss(options.speed_scale_noise_per_m * dist);
    truth(4) += gauss(options.gyro_bias_noise_rad2_per_s3 * kDt);
    return {ds_m, dyaw_m};
  }
  Pose2 true_pose() const { return {truth(0), truth(1), truth(2)}; }
};

double pose_nees(const PoseFilter& f, const Pose2& truth) {
  const Eigen::Vector3d e(f.pose().x - truth.x, f.pose().y - truth.y,
                          normalize_angle(f.pose().yaw - truth.yaw));
  return e.dot(f.pose_covariance().ldlt().solve(e));
}

TEST(FilterPose, NeesOfScanMatchedPoseUpdatesIsWithinTheChiSquareBand) {
  const PoseFilterOptions options;
  const Eigen::Matrix3d R = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.01 * 0.01).asDiagonal();
  const Eigen::Matrix3d P0 = Eigen::Vector3d(0.2 * 0.2, 0.2 * 0.2, 0.05 * 0.05).asDiagonal();
  constexpr int kRuns = 40, kSteps = 6000;  // 40 runs of 2 min, a match every second
  double nees_sum = 0.0, final_nees_sum = 0.0;
  int nees_count = 0;
  double worst_position_error = 0.0;
  for (int run = 0; run < kRuns; ++run) {
    Simulation sim(options, 1000u + static_cast<unsigned>(run));
    PoseFilter filter(options);
    // Start from a pose drawn from the initial covariance.
    const Pose2 t0 = sim.true_pose();
    filter.initialize(Pose2{t0.x + 0.2 * sim.normal(sim.rng), t0.y + 0.2 * sim.normal(sim.rng),
                            t0.yaw + 0.05 * sim.normal(sim.rng)},
                      P0);
    for (int k = 1; k <= kSteps; ++k) {
      const Eigen::Vector2d u = sim.step(k * kDt);
      filter.predict(u(0), u(1), kDt);
      if (k % 50 == 0) {
        const Pose2 t = sim.true_pose();
        const Pose2 z{t.x + 0.05 * sim.normal(sim.rng), t.y + 0.05 * sim.normal(sim.rng),
                      t.yaw + 0.01 * sim.normal(sim.rng)};
        ASSERT_TRUE(filter.update_pose(z, R).accepted);  // no gate by default
      }
      if (k % 500 == 250) {  // time-averaged NEES, sampled mid-interval (after 0.5 s of prediction)
        nees_sum += pose_nees(filter, sim.true_pose());
        ++nees_count;
      }
    }
    final_nees_sum += pose_nees(filter, sim.true_pose());
    const Pose2 t = sim.true_pose();
    worst_position_error =
        std::max(worst_position_error, std::hypot(filter.pose().x - t.x, filter.pose().y - t.y));
  }
  // Final NEES: kRuns independent samples, their sum is chi-square with 3 * kRuns dof.
  const double lo = chi_square_quantile(0.025, 3 * kRuns) / kRuns,
               hi = chi_square_quantile(0.975, 3 * kRuns) / kRuns;
  const double final_nees = final_nees_sum / kRuns, mean_nees = nees_sum / nees_count;
  std::printf("[ NEES ] final %.3f, time-averaged %.3f over %d samples, 95%% band [%.3f, %.3f]\n", final_nees,
              mean_nees, nees_count, lo, hi);
  EXPECT_GT(final_nees, lo);
  EXPECT_LT(final_nees, hi);
  // Samples within a run are correlated, so the band of kRuns independent samples is the conservative one.
  EXPECT_GT(mean_nees, lo);
  EXPECT_LT(mean_nees, hi);
  EXPECT_LT(worst_position_error, 0.1);  // converged from 0.2 m initial sigma to a few cm
}

TEST(FilterPose, HeadingErrorMakesTheLateralUncertaintyDominate) {
  PoseFilterOptions options;
  options.estimate_speed_scale = false;
  PoseFilter filter(options);
  filter.initialize(Pose2{}, Eigen::Vector3d(1e-4, 1e-4, 1e-4).asDiagonal());
  for (int k = 0; k < 500; ++k) filter.predict(0.1, 0.0, kDt);  // 50 m straight along x
  EXPECT_GT(filter.pose_covariance()(1, 1), 10.0 * filter.pose_covariance()(0, 0));
}

TEST(FilterPose, CovarianceGrowsWithoutUpdates) {
  PoseFilter filter;
  filter.initialize(Pose2{}, Eigen::Matrix3d::Identity() * 1e-4);
  double previous_trace = filter.pose_covariance().trace();
  for (int k = 0; k < 500; ++k) {
    filter.predict(0.1, 0.002, kDt);
    const double trace = filter.pose_covariance().trace();
    EXPECT_GT(trace, previous_trace);
    previous_trace = trace;
  }
  // Standing still, only the gyro terms grow the heading variance.
  const double yaw_var = filter.pose_covariance()(2, 2), x_var = filter.pose_covariance()(0, 0);
  filter.predict(0.0, 0.0, 1.0);
  EXPECT_GT(filter.pose_covariance()(2, 2), yaw_var);
  EXPECT_NEAR(filter.pose_covariance()(0, 0), x_var, 1e-12);
}

TEST(FilterPose, PoseNoiseWidensThePoseOnly) {
  PoseFilter f;
  f.initialize(Pose2{1.0, 2.0, 0.3}, Eigen::Vector3d(0.01, 0.02, 0.001).asDiagonal());
  const PoseFilter::Covariance before = f.covariance();
  f.add_pose_noise(Eigen::Vector3d(0.04, 0.04, 0.0025).asDiagonal());
  EXPECT_NEAR(f.pose_covariance()(0, 0), 0.05, 1e-12);
  EXPECT_NEAR(f.pose_covariance()(1, 1), 0.06, 1e-12);
  EXPECT_NEAR(f.pose_covariance()(2, 2), 0.0035, 1e-12);
  const Eigen::Matrix2d kb = f.covariance().bottomRightCorner<2, 2>();  // k and b: unchanged
  EXPECT_TRUE(kb == before.bottomRightCorner(2, 2));
  EXPECT_EQ(f.pose().x, 1.0);
  EXPECT_THROW(f.add_pose_noise(Eigen::Vector3d(-0.01, 0.0, 0.0).asDiagonal()), InputError);
  PoseFilter uninitialized;
  EXPECT_THROW(uninitialized.add_pose_noise(Eigen::Matrix3d::Zero()), OptionsError);
}

TEST(FilterPose, GateRejectsAnOutlierAndKeepsTheState) {
  PoseFilterOptions options;
  options.gate_probability = 0.99;
  PoseFilter filter(options);
  filter.initialize(Pose2{10.0, 5.0, 0.5}, Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  const Eigen::Matrix3d R = Eigen::Vector3d(0.0025, 0.0025, 1e-4).asDiagonal();
  const PoseFilter::State before = filter.state();
  const PoseUpdate outlier = filter.update_pose(Pose2{12.0, 5.0, 0.5}, R);  // 2 m off, sigma ~0.1 m
  EXPECT_FALSE(outlier.accepted);
  EXPECT_NEAR(outlier.gate, chi_square_quantile(0.99, 3), 1e-9);
  EXPECT_GT(outlier.mahalanobis2, outlier.gate);
  EXPECT_NEAR(outlier.innovation(0), 2.0, 1e-12);
  EXPECT_TRUE(filter.state().isApprox(before));
  const PoseUpdate inlier = filter.update_pose(Pose2{10.05, 4.98, 0.51}, R);
  EXPECT_TRUE(inlier.accepted);
  EXPECT_LT(inlier.mahalanobis2, inlier.gate);
  const PositionUpdate gps_outlier =
      filter.update_position(Vec2{10.0, 9.0}, Eigen::Matrix2d::Identity() * 1e-4, Vec2{});
  EXPECT_FALSE(gps_outlier.accepted);
  EXPECT_NEAR(gps_outlier.gate, chi_square_quantile(0.99, 2), 1e-9);
}

TEST(FilterPose, AngleResidualIsWrapped) {
  PoseFilter filter;
  filter.initialize(Pose2{0.0, 0.0, 3.1}, Eigen::Matrix3d::Identity() * 0.01);
  const PoseUpdate u = filter.update_pose(Pose2{0.0, 0.0, -3.1}, Eigen::Matrix3d::Identity() * 0.01);
  EXPECT_NEAR(u.innovation(2), 2.0 * std::numbers::pi - 6.2, 1e-12);
  EXPECT_NEAR(u.mahalanobis2, u.innovation(2) * u.innovation(2) / 0.02, 1e-9);
  EXPECT_GT(std::abs(filter.pose().yaw), 3.1);  // moved towards pi, not back through 0
}

TEST(FilterPose, GpsWithLeverArmOnATurningCarGivesTheCarPosition) {
  // A car on a 10 m radius circle at 5 m/s; the antenna is 1.2 m ahead and 0.4 m left of the car origin.
  const Vec2 lever{1.2, 0.4};
  const double v = 5.0, w = 0.5, radius = v / w;
  auto truth_at = [&](double t) {
    return Pose2{radius * std::sin(w * t), radius * (1.0 - std::cos(w * t)), normalize_angle(w * t)};
  };
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.02);
  PoseFilterOptions options;
  options.estimate_speed_scale = false;
  options.estimate_gyro_bias = false;
  // Returns the RMS position error of the car origin after a 20 s convergence.
  auto run = [&](Vec2 lever_in_filter) {
    PoseFilter filter(options);
    filter.initialize(Pose2{0.3, -0.2, 0.1}, Eigen::Vector3d(1.0, 1.0, 0.1).asDiagonal());
    double sum_sq = 0.0;
    int n = 0;
    for (int k = 1; k <= 50 * 60; ++k) {
      filter.predict(v * kDt, w * kDt, kDt);
      const double t = k * kDt;
      if (k % 50 == 0) {
        const Vec2 antenna = truth_at(t).apply(lever);
        filter.update_position({antenna.x + noise(rng), antenna.y + noise(rng)},
                               Eigen::Matrix2d::Identity() * 4e-4, lever_in_filter);
      }
      if (t > 20.0) {
        const Pose2 truth = truth_at(t);
        sum_sq += std::pow(filter.pose().x - truth.x, 2) + std::pow(filter.pose().y - truth.y, 2);
        ++n;
      }
    }
    return std::sqrt(sum_sq / n);
  };
  const double with_lever = run(lever), without = run(Vec2{});
  std::printf("[ lever arm ] rms car position error %.4f m with the lever arm, %.4f m without\n", with_lever,
              without);
  EXPECT_LT(with_lever, 0.04);  // GPS noise 2 cm; the default process noise lets the heading wander ~0.5 deg
  EXPECT_GT(without, 1.0);      // the antenna track, ~|lever| = 1.26 m off the car origin
}

TEST(FilterPose, RequiresInitialization) {
  PoseFilter filter;
  EXPECT_FALSE(filter.initialized());
  EXPECT_THROW(filter.predict(1.0, 0.0, kDt), OptionsError);
  filter.initialize(Pose2{}, Eigen::Matrix3d::Identity());
  EXPECT_TRUE(filter.initialized());
  EXPECT_NEAR(filter.speed_scale(), 1.0, 0.0);
  filter.reset();
  EXPECT_FALSE(filter.initialized());
  PoseFilterOptions bad;
  bad.gate_probability = 1.5;
  EXPECT_THROW(PoseFilter{bad}, OptionsError);
}

}  // namespace
}  // namespace perennial::filter
