#include "perennial/sensor/occupancy_vector_builder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {
namespace {

constexpr double kSpeed = 5.0;    // m/s along the odometry x axis
constexpr double kWallX = 20.0;   // wall across the road, odometry frame
constexpr double kLidarX = 0.5, kLidarZ = 1.8;

Eigen::Isometry3d lidar_mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(kLidarX, 0.0, kLidarZ);
  return T;
}

// One 10 Hz sweep ray-cast in a world of flat ground (z = 0) and a wall at x = 20 m (|y| < 15 m, 3 m high),
// while the car drives forward at 5 m/s: the sensor moves 0.5 m during the sweep.
LidarRevolution moving_sweep() {
  LidarRevolution rev;
  const int sequences = 1808;
  for (int s = 0; s < sequences; ++s) {
    const double az = 2 * std::numbers::pi * s / sequences;
    for (int l = 0; l < 16; ++l) {
      const double t = 100.0 + vlp16::firing_offset_s(0, l) + s * vlp16::kSequencePeriod_s;
      const double el = vlp16::kDefaultElevation_deg[l] * std::numbers::pi / 180;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), -std::cos(el) * std::sin(az), std::sin(el));
      const Eigen::Vector3d origin(kSpeed * (t - 100.0) + kLidarX, 0.0, kLidarZ);  // odometry frame
      double range = 1e9;
      if (dir.x() > 0) {
        const double r = (kWallX - origin.x()) / dir.x();
        const Eigen::Vector3d hit = origin + r * dir;
        if (std::abs(hit.y()) < 15.0 && hit.z() > 0.0 && hit.z() < 3.0) range = r;
      }
      if (dir.z() < 0) range = std::min(range, -origin.z() / dir.z());
      if (range > 100.0) continue;
      const Eigen::Vector3d p = range * dir;
      LidarPoint q;
      q.x = static_cast<float>(p.x()), q.y = static_cast<float>(p.y()), q.z = static_cast<float>(p.z());
      q.distance = static_cast<float>(range);
      q.time = t;
      rev.points.push_back(q);
    }
  }
  rev.start_time = rev.points.front().time;
  rev.end_time = rev.points.back().time;
  return rev;
}

Pose2 driving(double t) { return {kSpeed * (t - 100.0), 0.0, 0.0}; }

// Spread in x of the wall points (those beyond 10 m ahead).
double wall_spread(const OccupancyVector& v, double* mean_x) {
  double lo = 1e9, hi = -1e9, sum = 0;
  int n = 0;
  for (const Point2f& p : v.points)
    if (p.x > 10.0f) lo = std::min<double>(lo, p.x), hi = std::max<double>(hi, p.x), sum += p.x, ++n;
  EXPECT_GT(n, 100);
  *mean_x = sum / n;
  return hi - lo;
}

TEST(OccupancyVectorBuilder, MotionCompensationStraightensAWall) {
  const LidarRevolution rev = moving_sweep();
  OccupancyVectorBuilder builder({}, lidar_mount());
  const OccupancyVector v = builder.build(rev, driving);
  EXPECT_DOUBLE_EQ(v.stamp, rev.end_time);
  EXPECT_NEAR(v.sensor_origin_car.x, kLidarX, 1e-12);
  double mean = 0;
  EXPECT_LT(wall_spread(v, &mean), 0.01);
  // At the reference time (the last point) the car is 0.5 m further: the wall is 19.5 m from its origin.
  EXPECT_NEAR(mean, kWallX - kSpeed * (rev.end_time - 100.0), 0.005);

  OccupancyVectorOptions off;
  off.motion_compensation = false;
  const OccupancyVector smeared = OccupancyVectorBuilder(off, lidar_mount()).build(rev, {});
  EXPECT_GT(wall_spread(smeared, &mean), 0.4);  // seen at the start and the end of the sweep: 0.5 m apart

  OccupancyVectorOptions first;
  first.reference = SweepReference::kFirstPoint;
  const OccupancyVector at_start = OccupancyVectorBuilder(first, lidar_mount()).build(rev, driving);
  EXPECT_LT(wall_spread(at_start, &mean), 0.01);
  EXPECT_NEAR(mean, kWallX, 0.005);
  EXPECT_DOUBLE_EQ(at_start.stamp, rev.start_time);
}

TEST(OccupancyVectorBuilder, KeepsOnlyTheHeightAndRangeBands) {
  // Static car; points given in the sensor frame, 1.8 m above the ground.
  LidarRevolution rev;
  auto add = [&](double x, double y, double z_car) {
    LidarPoint p;
    p.x = static_cast<float>(x - kLidarX), p.y = static_cast<float>(y), p.z = static_cast<float>(z_car - kLidarZ);
    p.distance = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
    p.time = 1.0;
    rev.points.push_back(p);
  };
  add(8.0, 1.0, 0.0);    // ground: dropped
  add(8.0, 2.0, 1.0);    // 1.0 m high: kept
  add(8.0, 3.0, 0.3);    // below 0.5 m: dropped
  add(8.0, 4.0, 2.0);    // above 1.7 m: dropped
  add(0.9, 0.0, 1.5);    // 0.4 m from the sensor (the car's roof rack): dropped
  add(-120.0, 0.0, 1.0); // beyond 100 m: dropped
  add(-5.0, -6.0, 1.69); // kept
  const auto still = [](double) { return Pose2{10.0, -3.0, 0.7}; };  // any constant pose: no motion
  const OccupancyVector v = OccupancyVectorBuilder({}, lidar_mount()).build(rev, still);
  ASSERT_EQ(v.points.size(), 2u);
  EXPECT_NEAR(v.points[0].x, 8.0, 1e-5);
  EXPECT_NEAR(v.points[0].y, 2.0, 1e-5);
  EXPECT_NEAR(v.points[1].x, -5.0, 1e-5);
  EXPECT_NEAR(v.points[1].y, -6.0, 1e-5);
}

TEST(OccupancyVectorBuilder, RotationDuringTheSweepIsCompensated) {
  // A car turning at 1 rad/s: a point seen when the car's yaw was 0 ends up rotated by -yaw(ref).
  LidarRevolution rev;
  LidarPoint p;
  p.x = 10.0f - static_cast<float>(kLidarX), p.y = 0.0f, p.z = 0.0f;  // 1.8 m high in the car frame
  p.distance = 9.5f;
  p.time = 0.0;
  rev.points.push_back(p);
  p.x = 1.0f, p.time = 0.1;
  p.distance = 0.8f;  // too close: dropped, but its time sets the reference
  rev.points.push_back(p);
  OccupancyVectorOptions options;
  options.max_height_m = 2.0;
  const auto turning = [](double t) { return Pose2{0.0, 0.0, 1.0 * t}; };
  const OccupancyVector v = OccupancyVectorBuilder(options, lidar_mount()).build(rev, turning);
  ASSERT_EQ(v.points.size(), 1u);
  EXPECT_NEAR(v.points[0].x, 10.0 * std::cos(-0.1), 1e-5);
  EXPECT_NEAR(v.points[0].y, 10.0 * std::sin(-0.1), 1e-5);
}

TEST(OccupancyVectorBuilder, LevellingWithPitchMovesPointsAcrossTheBand) {
  // Nose pitched down 0.1 rad: a point 10 m ahead at 1 m "height" in the tilted car frame is on the ground.
  LidarRevolution rev;
  LidarPoint p;
  p.x = 10.0f - static_cast<float>(kLidarX), p.z = 1.0f - static_cast<float>(kLidarZ);
  p.distance = 9.5f;
  rev.points.push_back(p);
  const auto still = [](double) { return Pose2{}; };
  const OccupancyVectorBuilder builder({}, lidar_mount());
  EXPECT_EQ(builder.build(rev, still).points.size(), 1u);
  const auto pitched = [](double) { return RollPitch{0.0, 0.1}; };
  // Ry(0.1) * (10, 0, 1): z = -10 sin 0.1 + cos 0.1 = -0.003 m
  EXPECT_EQ(builder.build(rev, still, pitched).points.size(), 0u);
  const auto rolled = [](double) { return RollPitch{0.05, 0.0}; };
  const OccupancyVector v = builder.build(rev, still, rolled);
  ASSERT_EQ(v.points.size(), 1u);
  EXPECT_NEAR(v.points[0].y, -std::sin(0.05) * 1.0, 1e-5);  // Rx(roll) * (10, 0, 1): y = -sin(roll) z
}

TEST(OccupancyVectorBuilder, RejectsBadOptions) {
  OccupancyVectorOptions o;
  o.min_height_m = 2.0;
  EXPECT_THROW(OccupancyVectorBuilder(o, lidar_mount()), OptionsError);
  OccupancyVectorOptions r;
  r.min_range_m = 200.0;
  EXPECT_THROW(OccupancyVectorBuilder(r, lidar_mount()), OptionsError);
  const OccupancyVectorBuilder ok({}, lidar_mount());
  EXPECT_THROW((void)ok.build(moving_sweep(), {}), OptionsError);  // compensation without a pose function
}

}  // namespace
}  // namespace perennial::sensor
