#include "perennial/filter/gps_odometry_fusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

using sensor::GpsFix;
using sensor::ImuSample;
using sensor::WheelSpeeds;

// A 3-minute drive in the parking lot: accelerate, then alternate straights and turns of both signs.
struct Drive {
  static constexpr double kFine = 0.001;  // truth integration step [s]
  double duration = 180.0;
  std::vector<Pose2> truth;  // at every kFine
  Vec2 lever{0.9, -0.3};
  double wheel_scale = 1.015;  // wheels read 1.5 % fast (tyre radius)
  double gyro_bias = 0.003;    // rad/s
  Georeference georef;

  static double speed(double t) { return std::min(4.0, 1.0 * t); }
  static double yaw_rate(double t) {
    return (std::fmod(t, 40.0) > 25.0 ? 0.25 : 0.0) * (std::fmod(t, 80.0) > 40.0 ? -1 : 1);
  }

  Drive() {
    Pose2 p{5.0, -3.0, 0.7};
    const auto n = static_cast<int>(duration / kFine);
    truth.reserve(static_cast<std::size_t>(n) + 1);
    truth.push_back(p);
    for (int i = 0; i < n; ++i) {
      const double t = i * kFine, ds = speed(t + 0.5 * kFine) * kFine,
                   dyaw = yaw_rate(t + 0.5 * kFine) * kFine;
      const double mid = p.yaw + 0.5 * dyaw;
      p = {p.x + ds * std::cos(mid), p.y + ds * std::sin(mid), normalize_angle(p.yaw + dyaw)};
      truth.push_back(p);
    }
  }
  Pose2 at(double t) const { return truth[static_cast<std::size_t>(std::lround(t / kFine))]; }

  void make(std::vector<WheelSpeeds>& wheels, std::vector<ImuSample>& imu, std::vector<GpsFix>& fixes) const {
    std::mt19937 rng(42);
    std::normal_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i * 0.02 <= duration; ++i) {
      const double t = i * 0.02, v = wheel_scale * speed(t), w = yaw_rate(t), half = 0.5 * w * 1.51;
      wheels.push_back({t, v - half, v + half, v - half + 0.01 * unit(rng), v + half + 0.01 * unit(rng)});
    }
    for (int i = 0; i * 0.005 <= duration; ++i) {
      const double t = i * 0.005 + 0.002;
      imu.push_back({t, 0.0, 0.0, yaw_rate(t) + gyro_bias + 0.002 * unit(rng)});
    }
    for (int i = 0; i <= static_cast<int>(duration) - 1; ++i) {
      const double t = i + 0.5;
      if (t > 100.0 && t < 112.0) continue;  // a 12 s dropout (trees)
      const Vec2 a = at(t).apply(lever);
      GpsFix f;
      f.stamp = t;
      f.sigma_east_m = f.sigma_north_m = 0.02;
      f.quality = (i % 17 == 5) ? GpsFix::Quality::kSingle : GpsFix::Quality::kRtkFixed;
      const double err = f.quality == GpsFix::Quality::kSingle ? 2.0 : 0.02;  // single fixes are metres off
      const GeoPoint g = georef.to_geographic({a.x + err * unit(rng), a.y + err * unit(rng), 0.0});
      f.latitude_deg = g.latitude_deg;
      f.longitude_deg = g.longitude_deg;
      f.altitude_m = g.altitude_m;
      fixes.push_back(f);
    }
  }
};

TEST(FilterGpsFusion, RecoversTheCarTrajectoryWithLeverArmScaleAndBias) {
  const Drive drive;
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> fixes;
  drive.make(wheels, imu, fixes);
  GpsFusionOptions options;
  options.lever_arm_car = drive.lever;
  options.filter.speed_scale_initial_sigma = 0.03;
  options.filter.gyro_bias_initial_sigma_rad_s = 0.005;
  const GpsFusionResult r = fuse_gps_odometry(wheels, imu, fixes, drive.georef, options);

  const GpsFusionReport& rep = r.report;
  EXPECT_EQ(rep.fixes_total, fixes.size());
  EXPECT_GT(rep.fixes_rejected_quality, 5u);
  EXPECT_EQ(rep.fixes_rejected_gate, 0u);
  EXPECT_GT(rep.fixes_before_initialization,
            0u);  // the car starts from rest: the first fixes are < 1 m apart
  EXPECT_LT(rep.initialization_time, 5.0);
  ASSERT_EQ(rep.dropouts.size(), 1u);
  EXPECT_NEAR(rep.dropouts[0].start, 99.5, 1e-9);
  EXPECT_NEAR(rep.dropouts[0].end, 112.5, 1e-9);

  ASSERT_EQ(r.position_variance.size(), r.trajectory.size());
  ASSERT_TRUE(r.trajectory.has_covariance());
  EXPECT_NEAR(r.trajectory[1].stamp - r.trajectory[0].stamp, 0.02, 1e-9);  // 50 Hz output

  // After 30 s of convergence: centimetre accuracy outside the dropout, bounded drift inside it.
  double sum_sq = 0.0, max_in_dropout = 0.0, var_before = 0.0, var_in_dropout = 0.0;
  int n = 0;
  for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
    const TimedPose& p = r.trajectory[i];
    const Pose2 truth = drive.at(p.stamp);
    const double e = std::hypot(p.pose.x - truth.x, p.pose.y - truth.y);
    if (p.stamp > 99.0 && p.stamp < 113.0) {
      max_in_dropout = std::max(max_in_dropout, e);
      var_in_dropout = std::max(var_in_dropout, r.position_variance[i]);
    } else if (p.stamp > 30.0) {
      sum_sq += e * e;
      ++n;
      if (p.stamp < 99.0) var_before = std::max(var_before, r.position_variance[i]);
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  std::printf("[ GPS fusion ] rms %.4f m, max in dropout %.4f m, k %.5f (true %.5f), b %.5f (true %.5f)\n",
              rms, max_in_dropout, r.final_speed_scale, 1.0 / drive.wheel_scale, r.final_gyro_bias,
              drive.gyro_bias);
  EXPECT_LT(rms, 0.03);
  EXPECT_LT(max_in_dropout, 0.3);
  EXPECT_GT(var_in_dropout, 4.0 * var_before);  // sigma_g grows while the GPS is away
  EXPECT_NEAR(r.final_speed_scale, 1.0 / drive.wheel_scale, 0.003);
  EXPECT_NEAR(r.final_gyro_bias, drive.gyro_bias, 0.001);
}

TEST(FilterGpsFusion, StartsFromAGivenPoseAndRejectsBackwardFixes) {
  const Drive drive;
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> fixes;
  drive.make(wheels, imu, fixes);
  GpsFusionOptions options;
  options.lever_arm_car = drive.lever;
  options.initial_pose = drive.at(0.0);
  const GpsFusionResult r = fuse_gps_odometry(wheels, imu, fixes, drive.georef, options);
  EXPECT_NEAR(r.trajectory.start_time(), 0.0, 1e-12);
  EXPECT_EQ(r.report.fixes_before_initialization, 0u);
  const Pose2 truth = drive.at(r.trajectory.end_time());
  EXPECT_LT(
      std::hypot(r.trajectory.poses().back().pose.x - truth.x, r.trajectory.poses().back().pose.y - truth.y),
      0.05);

  std::swap(fixes[10], fixes[11]);
  EXPECT_THROW((void)fuse_gps_odometry(wheels, imu, fixes, drive.georef, options), InputError);
}

TEST(FilterGpsFusion, AFixKilometresOffIsRejectedAndReported) {
  const Drive drive;
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> fixes;
  drive.make(wheels, imu, fixes);
  GpsFusionOptions options;
  options.lever_arm_car = drive.lever;
  options.rtk_only = true;
  const GpsFusionResult clean = fuse_gps_odometry(wheels, imu, fixes, drive.georef, options);
  // A corrupted record: 0.05 deg of latitude (5.6 km) on one RTK fix at t = 60.5 s.
  std::vector<GpsFix> bad = fixes;
  GpsFix* f = nullptr;
  for (GpsFix& x : bad)
    if (std::abs(x.stamp - 60.5) < 1e-9) f = &x;
  ASSERT_NE(f, nullptr);
  ASSERT_EQ(f->quality, GpsFix::Quality::kRtkFixed);
  f->latitude_deg += 0.05;
  const GpsFusionResult r = fuse_gps_odometry(wheels, imu, bad, drive.georef, options);
  EXPECT_EQ(r.report.fixes_rejected_gate, clean.report.fixes_rejected_gate + 1);
  ASSERT_FALSE(r.report.rejected.empty());
  bool found = false;
  for (const auto& x : r.report.rejected)
    if (std::abs(x.stamp - 60.5) < 1e-9) found = x.distance_m > 5000.0;
  EXPECT_TRUE(found);
  EXPECT_EQ(r.report.restarts, 0u);
  const std::vector<std::string> w = gps_fusion_warnings(r.report);
  ASSERT_FALSE(w.empty());
  EXPECT_NE(w.front().find("rejected as an outlier"), std::string::npos) << w.front();
  // A rejected fix leaves the state as it was: the path is that of the drive without the fix.
  std::vector<GpsFix> without;
  for (const GpsFix& x : fixes)
    if (std::abs(x.stamp - 60.5) > 1e-9) without.push_back(x);
  const GpsFusionResult d = fuse_gps_odometry(wheels, imu, without, drive.georef, options);
  ASSERT_EQ(r.trajectory.size(), d.trajectory.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    worst = std::max(worst, std::hypot(r.trajectory[i].pose.x - d.trajectory[i].pose.x,
                                       r.trajectory[i].pose.y - d.trajectory[i].pose.y));
  EXPECT_LT(worst, 1e-9);
  EXPECT_GT(clean.report.fixes_used, r.report.fixes_used);
}

TEST(FilterGpsFusion, RestartsOnTheFixesWhenTheyKeepDisagreeingWithThePrediction) {
  const Drive drive;
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> fixes;
  drive.make(wheels, imu, fixes);
  // The wheels stop reporting motion for 20 s while the car drives on: the prediction is wrong, the fixes
  // right.
  for (WheelSpeeds& w : wheels)
    if (w.stamp > 130.0 && w.stamp < 150.0) w.front_left = w.front_right = w.rear_left = w.rear_right = 0.0;
  GpsFusionOptions options;
  options.lever_arm_car = drive.lever;
  const GpsFusionResult r = fuse_gps_odometry(wheels, imu, fixes, drive.georef, options);
  EXPECT_GE(r.report.restarts, 1u);
  const Pose2 truth = drive.at(r.trajectory.end_time());
  const Pose2& end = r.trajectory.poses().back().pose;
  EXPECT_LT(std::hypot(end.x - truth.x, end.y - truth.y), 0.1);
}

TEST(FilterGpsFusion, CannotInitializeWithoutMotion) {
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> fixes;
  for (int i = 0; i < 500; ++i) wheels.push_back({i * 0.02, 0, 0, 0, 0});
  const Georeference georef;
  for (int i = 0; i < 10; ++i) {
    GpsFix f;
    f.stamp = i;
    f.latitude_deg = georef.origin().latitude_deg;
    f.longitude_deg = georef.origin().longitude_deg;
    f.quality = GpsFix::Quality::kRtkFixed;
    fixes.push_back(f);
  }
  EXPECT_THROW((void)fuse_gps_odometry(wheels, imu, fixes, georef), InputError);
}

}  // namespace
}  // namespace perennial::filter
