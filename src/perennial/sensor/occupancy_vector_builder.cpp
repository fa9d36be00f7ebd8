#include "perennial/sensor/occupancy_vector_builder.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

Eigen::Matrix3d levelling(const RollPitch& a) {
  return (Eigen::AngleAxisd(a.pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(a.roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

double reference_time(const LidarRevolution& rev, SweepReference reference) {
  double lo = 0.0, hi = 0.0;
  if (rev.returns > 0) {  // the decoder's extent: also the returns its laser windows made no point of
    lo = rev.first_return_time;
    hi = rev.last_return_time;
  } else if (!rev.points.empty()) {
    const auto [a, b] =
        std::minmax_element(rev.points.begin(), rev.points.end(),
                            [](const LidarPoint& p, const LidarPoint& q) { return p.time < q.time; });
    lo = a->time;
    hi = b->time;
  } else {
    return rev.end_time;
  }
  switch (reference) {
    case SweepReference::kFirstPoint:
      return lo;
    case SweepReference::kMiddle:
      return 0.5 * (lo + hi);
    case SweepReference::kLastPoint:
      break;
  }
  return hi;
}

}  // namespace

namespace {

// k d + m > 0 (or >= 0) restricts [lo, hi] to a half-line of d, or to nothing (hi < lo), or not at all.
void keep_where_positive(double k, double m, double& lo, double& hi) {
  if (k > 0.0)
    lo = std::max(lo, -m / k);
  else if (k < 0.0)
    hi = std::min(hi, -m / k);
  else if (m <= 0.0)
    hi = -1.0;  // never
}

}  // namespace

LaserRangeWindows band_range_windows(const Vlp16Calibration& calibration,
                                     const OccupancyVectorOptions& options,
                                     const Eigen::Isometry3d& T_car_lidar, double margin_m, int sectors) {
  if (!(margin_m >= 0.0)) throw OptionsError("occupancy vector: the band window margin must be >= 0");
  if (sectors < 1 || sectors > 100000)
    throw OptionsError("occupancy vector: band window sectors must be in [1, 100000]");
  // A return at distance d and corrected azimuth a of a laser with elevation e and offsets (v, h) is, in
  // the lidar frame, p = d u(a) + o(a) with u = (ce ca, -ce sa, se) and o = (-v se ca + h sa, v se sa + h ca,
  // v ce) (the decoder's geometry), and T_car_lidar p in the car frame.
  //
  // Height: with the mount's third row r = (r0, r1, r2) and height tz,
  //   z(d, a) = d r2 se + r2 v ce + tz + [terms in ca, sa of amplitude at most g (d |ce| + w)],
  // g = |(r0, r1)| (the mount's tilt), w = |(h, v se)|. Over all azimuths z lies in
  //   [d (r2 se - g |ce|) + b - g w, d (r2 se + g |ce|) + b + g w],  b = r2 v ce + tz,
  // and the band is reachable where that meets [min_height - margin, max_height + margin]: two linear
  // inequalities in d, intersected with the range limits.
  //
  // Body box: over a sector of half-width s around a_m, |dp/da| <= d |ce| + w, so the car-frame xy of the
  // return is within rho(d) = s (d |ce| + w) of c(d) = xy(T_car_lidar p(d, a_m)), linear in d. Where the
  // disc of radius rho lies inside the box (shrunk by a millimetre for the float point), build() drops the
  // return for sure: four more linear inequalities give that run of d, cut off the window's end it covers.
  const Eigen::Matrix3d& R = T_car_lidar.linear();
  const Eigen::Vector3d t = T_car_lidar.translation();
  const double r0 = R(2, 0), r1 = R(2, 1), r2 = R(2, 2), tz = t.z();
  const double g = std::hypot(r0, r1);
  const double lo_band = options.min_height_m - margin_m, hi_band = options.max_height_m + margin_m;
  // The builder compares the float distance with the range limits: a millimetre of slack covers it.
  constexpr double kRangeSlack_m = 1e-3;
  constexpr double kBoxSlack_m = 1e-3;
  const bool box = options.ego_max_x_m > options.ego_min_x_m && options.ego_half_width_m > 0.0;
  const double sector_rad = 2.0 * std::numbers::pi / sectors;
  const double s = 0.5 * sector_rad + 1e-9;  // a point on a sector's edge may be rounded into the next one
  LaserRangeWindows out;
  out.sectors = sectors;
  out.windows.assign(16 * static_cast<std::size_t>(sectors), {});
  for (std::size_t i = 0; i < 16; ++i) {
    const LaserCorrection& c = calibration.lasers[i];
    const double se = std::sin(c.vert_correction_rad), ce = std::cos(c.vert_correction_rad),
                 ace = std::abs(ce);
    const double v = c.vert_offset_m, h = c.horiz_offset_m;
    const double w = std::hypot(h, v * se);
    const double b = r2 * v * ce + tz;
    double d_min = options.min_range_m - kRangeSlack_m, d_max = options.max_range_m + kRangeSlack_m;
    keep_where_positive(r2 * se + g * ace, b + g * w - lo_band, d_min, d_max);     // highest z >= band bottom
    keep_where_positive(-(r2 * se - g * ace), hi_band - b + g * w, d_min, d_max);  // lowest z <= band top
    for (int k = 0; k < sectors; ++k) {
      double lo = d_min, hi = d_max;  // lo > hi when the band is out of this beam's reach
      if (box && lo <= hi) {
        const double a = (k + 0.5) * sector_rad, ca = std::cos(a), sa = std::sin(a);
        const Eigen::Vector3d u(ce * ca, -ce * sa, se),
            o(-v * se * ca + h * sa, v * se * sa + h * ca, v * ce);
        const Eigen::Vector3d A = R * o + t, B = R * u;  // c(d) = A + d B
        const double rho0 = s * w + kBoxSlack_m, rho1 = s * ace;
        const double x0 = options.ego_min_x_m + kBoxSlack_m, x1 = options.ego_max_x_m - kBoxSlack_m;
        const double y1 = options.ego_half_width_m - kBoxSlack_m;
        double in_lo = 0.0, in_hi = 1e300;  // the d surely inside the box
        keep_where_positive(B.x() - rho1, A.x() - rho0 - x0, in_lo, in_hi);
        keep_where_positive(-B.x() - rho1, x1 - A.x() - rho0, in_lo, in_hi);
        keep_where_positive(-B.y() - rho1, y1 - A.y() - rho0, in_lo, in_hi);
        keep_where_positive(B.y() - rho1, y1 + A.y() - rho0, in_lo, in_hi);
        if (in_lo < in_hi) {  // the window keeps what is not surely dropped: one end cut, never a hole
          if (in_lo <= lo && in_hi > lo)
            lo = in_hi;
          else if (in_hi >= hi && in_lo < hi)
            hi = in_lo;
        }
      }
      out.windows[i * static_cast<std::size_t>(sectors) + static_cast<std::size_t>(k)] = {lo, hi};
    }
  }
  return out;
}

OccupancyVectorBuilder::OccupancyVectorBuilder(const OccupancyVectorOptions& options,
                                               const Eigen::Isometry3d& T_car_lidar)
    : options_(options), T_car_lidar_(T_car_lidar) {
  if (!(options.min_height_m < options.max_height_m))
    throw OptionsError("occupancy vector: min_height_m >= max_height_m");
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
  const Eigen::Matrix3d level_ref =
      roll_pitch_at ? levelling(roll_pitch_at(out.stamp)) : Eigen::Matrix3d::Identity();
  const Eigen::Vector3d origin = level_ref * T_car_lidar_.translation();
  out.sensor_origin_car = {origin.x(), origin.y()};

  // The pose and attitude change only with time: they are recomputed when the point is more than
  // kPoseStep_s newer than the last one computed (0.1 ms: 0.5 mm of travel at 5 m/s), not for every firing.
  constexpr double kPoseStep_s = 1e-4;
  double pose_time = 0.0, attitude_time = 0.0;
  bool have_pose = false, have_attitude = false;
  Pose2 T_ref_car;  // car at the point's time, seen from the car at the reference time
  double c_ref_car = 1.0, s_ref_car = 0.0;  // its cosine and sine, once per pose rather than per point
  Eigen::Matrix3d R_level_lidar = T_car_lidar_.linear();
  Eigen::Vector3d t_level_lidar = T_car_lidar_.translation();
  // Band windows in the decoder (band_range_windows) leave mostly points that stay: room for all of them.
  out.points.reserve(revolution.points.size());
  out.free_from.reserve(revolution.points.size());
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
    if (q.x() > options_.ego_min_x_m && q.x() < options_.ego_max_x_m &&
        std::abs(q.y()) < options_.ego_half_width_m)
      continue;
    if (options_.motion_compensation && (!have_pose || std::abs(p.time - pose_time) > kPoseStep_s)) {
      have_pose = true;
      pose_time = p.time;
      T_ref_car = T_ref_odom.compose(pose_at(p.time));
      c_ref_car = std::cos(T_ref_car.yaw);
      s_ref_car = std::sin(T_ref_car.yaw);
    }
    // T_ref_car.apply(q), with the cosine and sine computed once per pose.
    const Vec2 v{T_ref_car.x + c_ref_car * q.x() - s_ref_car * q.y(),
                 T_ref_car.y + s_ref_car * q.x() + c_ref_car * q.y()};
    out.points.push_back({static_cast<float>(v.x), static_cast<float>(v.y)});
    // Where the beam enters the band (it starts at the sensor's height and ends at q, inside the band).
    const double zs = t_level_lidar.z();
    double from = 0.0;
    if (zs > options_.max_height_m)
      from = (zs - options_.max_height_m) / (zs - q.z());
    else if (zs < options_.min_height_m)
      from = (options_.min_height_m - zs) / (q.z() - zs);
    out.free_from.push_back(static_cast<float>(std::clamp(from, 0.0, 1.0)));
  }
  return out;
}

}  // namespace perennial::sensor
