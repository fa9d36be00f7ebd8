#include "perennial/sensor/occupancy_vector_builder.hpp"

#include <algorithm>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

Eigen::Matrix3d levelling(const RollPitch& a) {
  return (Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double reference_time(const LidarRevolution& rev, SweepReference reference) {
  if (rev.points.empty()) return rev.end_time;
  const auto [lo, hi] = std::minmax_element(rev.points.begin(), rev.points.end(),
                                            [](const LidarPoint& a, const LidarPoint& b) { return a.time < b.time; });
  switch (reference) {
    case SweepReference::kFirstPoint: return lo->time;
    case SweepReference::kMiddle: return 0.5 * (lo->time + hi->time);
    case SweepReference::kLastPoint: break;
  }
  return hi->time;
}

}  // namespace

OccupancyVectorBuilder::OccupancyVectorBuilder(const OccupancyVectorOptions& options, const Eigen::Isometry3d& T_car_lidar)
    : options_(options), T_car_lidar_(T_car_lidar) {
  if (!(options.min_height_m < options.max_height_m)) throw OptionsError("occupancy vector: min_height_m >= max_height_m");
  if (!(options.min_range_m >= 0.0 && options.min_range_m < options.max_range_m))
    throw OptionsError("occupancy vector: need 0 <= min_range_m < max_range_m");
}

double OccupancyVectorBuilder::reference_time(const LidarRevolution& revolution) const {
  return sensor::reference_time(revolution, options_.reference);
}

OccupancyVector OccupancyVectorBuilder::build(const LidarRevolution& revolution, const PlanarPoseAt& pose_at,
                                              const RollPitchAt& roll_pitch_at) const {
  if (options_.motion_compensation && !pose_at)
    throw OptionsError("occupancy vector: motion compensation needs a pose function");
  OccupancyVector out;
  out.stamp = sensor::reference_time(revolution, options_.reference);
  const Pose2 T_ref_odom = options_.motion_compensation ? pose_at(out.stamp).inverse() : Pose2{};
  const Eigen::Matrix3d level_ref = roll_pitch_at ? levelling(roll_pitch_at(out.stamp)) : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d origin = level_ref * T_car_lidar_.translation();
  out.sensor_origin_car = {origin.x(), origin.y()};

  // The pose and attitude change only with time: they are recomputed when the point is more than
  // kPoseStep_s newer than the last one computed (0.1 ms: 0.5 mm of travel at 5 m/s), not for every firing.
  constexpr double kPoseStep_s = 1e-4;
  double pose_time = 0.0, attitude_time = 0.0;
  bool have_pose = false, have_attitude = false;
  Pose2 T_ref_car;  // car at the point's time, seen from the car at the reference time
  Eigen::Matrix3d R_level_lidar = T_car_lidar_.linear();
  Eigen::Vector3d t_level_lidar = T_car_lidar_.translation();
  out.points.reserve(revolution.points.size() / 4);
  for (const LidarPoint& p : revolution.points) {
    if (p.distance < options_.min_range_m || p.distance > options_.max_range_m) continue;
    if (roll_pitch_at && (!have_attitude || std::abs(p.time - attitude_time) > kPoseStep_s)) {
      have_attitude = true;
      attitude_time = p.time;
      const Eigen::Matrix3d level = levelling(roll_pitch_at(p.time));
      R_level_lidar = level * T_car_lidar_.linear();
      t_level_lidar = level * T_car_lidar_.translation();
    }
    const Eigen::Vector3d q = R_level_lidar * Eigen::Vector3d(p.x, p.y, p.z) + t_level_lidar;
    // The band first: most points (ground, roofs, canopies) leave here before any motion compensation.
    if (q.z() < options_.min_height_m || q.z() > options_.max_height_m) continue;
    if (q.x() > options_.ego_min_x_m && q.x() < options_.ego_max_x_m && std::abs(q.y()) < options_.ego_half_width_m)
      continue;
    if (options_.motion_compensation && (!have_pose || std::abs(p.time - pose_time) > kPoseStep_s)) {
      have_pose = true;
      pose_time = p.time;
      T_ref_car = T_ref_odom.compose(pose_at(p.time));
    }
    const Vec2 v = T_ref_car.apply({q.x(), q.y()});
    out.points.push_back({static_cast<float>(v.x), static_cast<float>(v.y)});
    // Where the beam enters the band (it starts at the sensor's height and ends at q, inside the band).
    const double zs = t_level_lidar.z();
    double from = 0.0;
    if (zs > options_.max_height_m) from = (zs - options_.max_height_m) / (zs - q.z());
    else if (zs < options_.min_height_m) from = (options_.min_height_m - zs) / (q.z() - zs);
    out.free_from.push_back(static_cast<float>(std::clamp(from, 0.0, 1.0)));
  }
  return out;
}

}  // namespace perennial::sensor
