#include "perennial/filter/odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

using sensor::ImuSample;
using sensor::WheelSpeeds;

// A car on a circle: forward speed v, yaw rate w; rear wheels at v -/+ w * track / 2.
struct Circle {
  double v = 5.0;
  double w = 0.4;
  double track = 1.51;
  std::vector<WheelSpeeds> wheels(double duration, double t0 = 0.0) const {
    std::vector<WheelSpeeds> out;
    for (int i = 0; i * 0.02 <= duration + 1e-9; ++i) {
      const double t = t0 + i * 0.02;
      const double l = v - 0.5 * w * track, r = v + 0.5 * w * track;
      out.push_back({t, l, r, l, r});
    }
    return out;
  }
  std::vector<ImuSample> imu(double duration, double t0 = 0.0, double bias = 0.0) const {
    std::vector<ImuSample> out;
    for (int i = 0; i * 0.005 <= duration + 0.01; ++i)
      out.push_back({t0 + i * 0.005 - 0.0013, 0.0, 0.0, w + bias});
    return out;
  }
  Pose2 at(double t) const {
    const double R = v / w;
    return {R * std::sin(w * t), R * (1.0 - std::cos(w * t)), normalize_angle(w * t)};
  }
};

TEST(OdometryIntegrator, CircleEndsWhereTheAnalyticPoseIs) {
  const Circle c;
  const double duration = 1.5 * 2.0 * std::numbers::pi / c.w;  // one and a half turns, ~23.6 s
  const auto result = integrate_odometry(c.wheels(duration), c.imu(duration));
  ASSERT_EQ(result.poses.size(), result.steps.size() + 1);
  const TimedPose& last = result.poses.back();
  const Pose2 truth = c.at(last.stamp);
  EXPECT_NEAR(last.pose.x, truth.x, 1e-3);
  EXPECT_NEAR(last.pose.y, truth.y, 1e-3);
  EXPECT_NEAR(normalize_angle(last.pose.yaw - truth.yaw), 0.0, 1e-9);
  EXPECT_TRUE(result.report.wheel_gaps.empty());
  EXPECT_TRUE(result.report.imu_gaps.empty());
  EXPECT_EQ(result.report.steps_without_gyro, 0u);
}

TEST(OdometryIntegrator, WheelYawRateGivesTheSameCircle) {
  const Circle c;
  OdometryOptions options;
  options.yaw_rate_source = OdometryOptions::YawRateSource::kRearWheels;
  const double duration = 10.0;
  const auto result = integrate_odometry(c.wheels(duration), {}, options);
  const Pose2 truth = c.at(result.poses.back().stamp);
  EXPECT_NEAR(result.poses.back().pose.x, truth.x, 1e-3);
  EXPECT_NEAR(result.poses.back().pose.y, truth.y, 1e-3);
}

TEST(OdometryIntegrator, GyroBiasOptionIsSubtracted) {
  const Circle c;
  OdometryOptions options;
  options.gyro_bias_rad_s = 0.01;
  const auto result = integrate_odometry(c.wheels(10.0), c.imu(10.0, 0.0, 0.01), options);
  EXPECT_NEAR(result.poses.back().pose.yaw, normalize_angle(c.w * result.poses.back().stamp), 1e-9);
}

TEST(OdometryIntegrator, StreamingWithALateGyroMatchesBatch) {
  const Circle c;
  const auto wheels = c.wheels(5.0);
  const auto imu = c.imu(5.0);
  const auto batch = integrate_odometry(wheels, imu);
  // Wheels first, then the IMU 80 ms late (less than max_gap_s: the integrator waits for it).
  OdometryIntegrator streaming;
  std::size_t j = 0;
  for (const WheelSpeeds& w : wheels) {
    streaming.add(w);
    while (j < imu.size() && imu[j].stamp <= w.stamp - 0.08) streaming.add(imu[j++]);
  }
  while (j < imu.size()) streaming.add(imu[j++]);
  streaming.finish();
  ASSERT_EQ(streaming.poses().size(), batch.poses.size());
  EXPECT_NEAR(streaming.poses().back().pose.x, batch.poses.back().pose.x, 1e-12);
  EXPECT_NEAR(streaming.poses().back().pose.yaw, batch.poses.back().pose.yaw, 1e-12);
  EXPECT_EQ(streaming.report().steps_without_gyro, 0u);
}

TEST(OdometryIntegrator, TimestampGoingBackwardsNamesStreamAndTime) {
  OdometryIntegrator integrator;
  integrator.add(WheelSpeeds{10.0, 1, 1, 1, 1});
  try {
    integrator.add(WheelSpeeds{9.5, 1, 1, 1, 1});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wheel speeds"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("9.5"), std::string::npos) << e.what();
  }
  integrator.add(ImuSample{10.0, 0, 0, 0});
  try {
    integrator.add(ImuSample{9.99, 0, 0, 0});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("IMU"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("9.99"), std::string::npos) << e.what();
  }
}

TEST(OdometryIntegrator, ReadingsNoCarMakesAreErrorsNamingStreamAndTime) {
  // A corrupt CAN frame (1e6 m/s) or a gyro fault would make the drive diverge with exit 0.
  OdometryIntegrator integrator;
  integrator.add(WheelSpeeds{10.0, 1, 1, 1, 1});
  try {
    integrator.add(WheelSpeeds{10.02, 1, 1, 1e6, 1});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("wheel speeds: 1e+06 m/s at t=10.02"), std::string::npos)
        << e.what();
  }
  try {
    integrator.add(ImuSample{10.0, 0, 0, -45.0});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("IMU: yaw rate -45"), std::string::npos) << e.what();
  }
  integrator.add(WheelSpeeds{10.04, 30, 30, 30, 30});  // 108 km/h and a sharp turn are a car's
  integrator.add(ImuSample{10.01, 0, 0, 2.0});
}

TEST(OdometryIntegrator, GapIsBridgedAndReported) {
  // Straight line at 2 m/s with wheel samples missing between 2.0 s and 2.5 s.
  std::vector<WheelSpeeds> wheels;
  std::vector<ImuSample> imu;
  for (int i = 0; i <= 250; ++i) {
    const double t = i * 0.02;
    if (t > 2.001 && t < 2.499) continue;
    wheels.push_back({t, 2.0, 2.0, 2.0, 2.0});
  }
  for (int i = 0; i <= 1000; ++i) imu.push_back({i * 0.005, 0, 0, 0});
  const auto result = integrate_odometry(wheels, imu);
  ASSERT_EQ(result.report.wheel_gaps.size(), 1u);
  EXPECT_NEAR(result.report.wheel_gaps[0].start, 2.0, 1e-9);
  EXPECT_NEAR(result.report.wheel_gaps[0].duration(), 0.5, 1e-9);
  EXPECT_NEAR(result.poses.back().pose.x, 10.0, 1e-9);
  EXPECT_EQ(result.report.duplicate_wheel_stamps, 0u);
  // The bridging step says so, and an increment inside it knows the whole gap's length.
  std::size_t bridged = 0;
  for (const OdometryStep& s : result.steps) bridged += s.bridged ? 1 : 0;
  EXPECT_EQ(bridged, 1u);
  const OdometryIncrement in_gap = increment_between(result.steps, 2.1, 2.2);
  EXPECT_NEAR(in_gap.bridged_s, 0.1, 1e-9);
  EXPECT_NEAR(in_gap.longest_bridged_step_s, 0.5, 1e-9);
  const OdometryIncrement before = increment_between(result.steps, 1.0, 1.9);
  EXPECT_EQ(before.bridged_s, 0.0);
  EXPECT_EQ(before.longest_bridged_step_s, 0.0);
}

TEST(OdometryIntegrator, IncrementBetweenTakesFractionsOfSteps) {
  std::vector<OdometryStep> steps{{0.0, 1.0, 1.0, 0.1}, {1.0, 2.0, 3.0, -0.2}};
  const OdometryIncrement inc = increment_between(steps, 0.5, 1.5);
  EXPECT_NEAR(inc.ds, 0.5 + 1.5, 1e-12);
  EXPECT_NEAR(inc.dyaw, 0.05 - 0.1, 1e-12);
  EXPECT_NEAR(inc.dt, 1.0, 1e-12);
  EXPECT_NEAR(increment_between(steps, -1.0, 5.0).ds, 4.0, 1e-12);
  EXPECT_THROW((void)increment_between(steps, 1.0, 0.0), OptionsError);
}

}  // namespace
}  // namespace perennial::filter
