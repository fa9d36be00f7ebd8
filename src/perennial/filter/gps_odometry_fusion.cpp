#include "perennial/filter/gps_odometry_fusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

using Quality = sensor::GpsFix::Quality;

struct LocalFix {
  double stamp;
  Vec2 antenna;  // in the local ENU frame [m]
  double var_east;
  double var_north;
};

bool usable_quality(Quality q, bool rtk_only) {
  if (q == Quality::kNone) return false;
  return !rtk_only || q == Quality::kRtkFixed || q == Quality::kRtkFloat;
}

// The car pose whose antenna (at lever_arm_car in the car frame) is at `antenna`, heading `yaw`.
Pose2 car_pose_at_antenna(const Vec2& antenna, double yaw, const Vec2& lever_arm_car) {
  const Vec2 lever_world = Pose2{0.0, 0.0, yaw}.apply(lever_arm_car);
  return {antenna.x - lever_world.x, antenna.y - lever_world.y, yaw};
}

// Fix pair initialization: the antenna's displacement between the two fixes, seen both in the local frame
// (GPS) and in the odometry frame, gives the rotation between the frames; this stays right when the car
// turns between the fixes or the antenna is off the car origin.
struct InitialPose {
  Pose2 pose;
  Eigen::Matrix3d covariance;
};

std::optional<InitialPose> initial_pose_from_fixes(const LocalFix& f0, const LocalFix& f1,
                                                   const Trajectory& odometry,
                                                   const GpsFusionOptions& options) {
  const Vec2 d_world{f1.antenna.x - f0.antenna.x, f1.antenna.y - f0.antenna.y};
  const double dist_world = std::hypot(d_world.x, d_world.y);
  if (dist_world <= options.init_min_distance_m) return std::nullopt;
  const auto o0 = odometry.at(f0.stamp), o1 = odometry.at(f1.stamp);
  if (!o0 || !o1) return std::nullopt;
  const Vec2 a0 = o0->apply(options.lever_arm_car), a1 = o1->apply(options.lever_arm_car);
  const Vec2 d_odom{a1.x - a0.x, a1.y - a0.y};
  // The odometry must agree that the car moved: a GPS jump while parked would give a random heading.
  if (std::hypot(d_odom.x, d_odom.y) < 0.5 * options.init_min_distance_m) return std::nullopt;
  const double rotation = std::atan2(d_world.y, d_world.x) - std::atan2(d_odom.y, d_odom.x);
  const double yaw = normalize_angle(o1->yaw + rotation);
  InitialPose init{car_pose_at_antenna(f1.antenna, yaw, options.lever_arm_car), Eigen::Matrix3d::Zero()};
  const double var0 = 0.5 * (f0.var_east + f0.var_north), var1 = 0.5 * (f1.var_east + f1.var_north);
  init.covariance(0, 0) = f1.var_east;
  init.covariance(1, 1) = f1.var_north;
  // Heading from a baseline of dist_world between two noisy positions, plus a floor for the odometry.
  init.covariance(2, 2) = (var0 + var1) / (dist_world * dist_world) +
                          options.init_heading_sigma_floor_rad * options.init_heading_sigma_floor_rad;
  return init;
}

}  // namespace

PoseFilterOptions gps_fusion_filter_defaults() {
  PoseFilterOptions o;
  o.gate_probability = 1.0 - 1e-6;
  return o;
}

std::vector<std::string> gps_fusion_warnings(const GpsFusionReport& report) {
  std::vector<std::string> out;
  constexpr std::size_t kListed = 3;
  for (std::size_t i = 0; i < report.rejected.size() && i < kListed; ++i) {
    const auto& r = report.rejected[i];
    out.push_back(
        fmt::format("GPS: fix at t={:.3f} rejected as an outlier: {:.2f} m from the filter's "
                    "position (the fix's sigma {:.3f} m)",
                    r.stamp, r.distance_m, r.sigma_m));
  }
  if (report.rejected.size() > kListed)
    out.push_back(fmt::format("GPS: {} more fixes rejected as outliers", report.rejected.size() - kListed));
  if (report.restarts > 0)
    out.push_back(fmt::format("GPS: the filter restarted {} time(s) on the fixes after a run of rejections",
                              report.restarts));
  return out;
}

void GpsFusionOptions::validate() const {
  odometry.validate();
  filter.validate();
  if (!(min_sigma_m > 0.0))
    throw OptionsError(fmt::format("GPS fusion: min_sigma_m must be > 0, got {}", min_sigma_m));
  if (!(sigma_scale > 0.0))
    throw OptionsError(fmt::format("GPS fusion: sigma_scale must be > 0, got {}", sigma_scale));
  if (!(init_min_distance_m > 0.0)) throw OptionsError("GPS fusion: init_min_distance_m must be > 0");
  if (!(init_heading_sigma_floor_rad >= 0.0))
    throw OptionsError("GPS fusion: init_heading_sigma_floor_rad must be >= 0");
  if (!(dropout_threshold_s > 0.0)) throw OptionsError("GPS fusion: dropout_threshold_s must be > 0");
  if (restart_after_rejections == 0) throw OptionsError("GPS fusion: restart_after_rejections must be >= 1");
  if (!std::isfinite(lever_arm_car.x) || !std::isfinite(lever_arm_car.y))
    throw OptionsError("GPS fusion: lever arm must be finite");
}

GpsFusionResult fuse_gps_odometry(std::span<const sensor::WheelSpeeds> wheels,
                                  std::span<const sensor::ImuSample> imu,
                                  std::span<const sensor::GpsFix> fixes, const Georeference& georeference,
                                  const GpsFusionOptions& options) {
  options.validate();
  GpsFusionResult out;
  GpsFusionReport& report = out.report;
  const OdometryResult odo = integrate_odometry(wheels, imu, options.odometry);
  report.odometry = odo.report;
  if (odo.steps.empty()) throw InputError("GPS fusion: fewer than two wheel-speed samples, no odometry");
  const Trajectory odometry(odo.poses);
  const double t_begin = odometry.start_time(), t_end = odometry.end_time();

  // Usable fixes in the local frame.
  std::vector<LocalFix> local;
  report.fixes_total = fixes.size();
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    const sensor::GpsFix& f = fixes[i];
    if (!std::isfinite(f.stamp) || !std::isfinite(f.latitude_deg) || !std::isfinite(f.longitude_deg))
      throw InputError(fmt::format("GPS: non-finite fix {} at t={:.6f} s", i, f.stamp));
    if (i > 0 && f.stamp < fixes[i - 1].stamp)
      throw InputError(fmt::format("GPS: timestamp goes backwards at t={:.6f} s (previous fix at t={:.6f} s)",
                                   f.stamp, fixes[i - 1].stamp));
    if (!usable_quality(f.quality, options.rtk_only)) {
      ++report.fixes_rejected_quality;
      continue;
    }
    if (f.stamp < t_begin || f.stamp > t_end) {
      ++report.fixes_outside_odometry;
      continue;
    }
    if (!std::isfinite(f.sigma_east_m) || !std::isfinite(f.sigma_north_m))
      throw InputError(fmt::format("GPS: non-finite sigma in fix {} at t={:.6f} s", i, f.stamp));
    const EnuPoint e = georeference.to_local({f.latitude_deg, f.longitude_deg, f.altitude_m});
    const double se = std::max(options.min_sigma_m, options.sigma_scale * f.sigma_east_m);
    const double sn = std::max(options.min_sigma_m, options.sigma_scale * f.sigma_north_m);
    local.push_back({f.stamp, {e.east, e.north}, se * se, sn * sn});
  }

  PoseFilter filter(options.filter);
  std::size_t next_fix = 0;
  double t_now = t_begin;
  std::vector<TimedPose> poses;
  std::vector<Eigen::Matrix3d> covariances;
  auto record = [&](double stamp) {
    poses.push_back({stamp, filter.pose()});
    covariances.push_back(filter.pose_covariance());
    out.position_variance.push_back(0.5 * (covariances.back()(0, 0) + covariances.back()(1, 1)));
  };

  if (options.initial_pose) {
    filter.initialize(*options.initial_pose, options.initial_covariance);
    record(t_begin);
  } else {
    for (std::size_t j = 1; j < local.size() && !filter.initialized(); ++j) {
      if (const auto init = initial_pose_from_fixes(local[0], local[j], odometry, options)) {
        filter.initialize(init->pose, init->covariance);
        t_now = local[j].stamp;
        report.fixes_before_initialization = j;
        report.fixes_used = 1;
        next_fix = j + 1;
      }
    }
    if (!filter.initialized())
      throw InputError(
          fmt::format("GPS fusion: cannot initialize: no usable fix more than {} m from the first one ({} "
                      "usable fixes) and "
                      "no initial pose given",
                      options.init_min_distance_m, local.size()));
  }
  report.initialization_time = t_now;

  double last_used = t_now;
  const Vec2 lever = options.lever_arm_car;
  std::size_t rejected_in_a_row = 0;
  for (const OdometryStep& step : odo.steps) {
    if (step.stamp1 <= t_now) continue;
    double from = std::max(t_now, step.stamp0);
    // The part of the step up to `to`: ds and dyaw are linear in time within a step.
    auto advance = [&](double to) {
      if (to <= from) return;
      const double fraction = (to - from) / step.dt();
      filter.predict(fraction * step.ds, fraction * step.dyaw, to - from);
      from = to;
    };
    while (next_fix < local.size() && local[next_fix].stamp <= step.stamp1) {
      const LocalFix& f = local[next_fix++];
      advance(f.stamp);  // predict to the fix time exactly: at 10 m/s, 10 ms is 10 cm
      const PositionUpdate r =
          filter.update_position(f.antenna, Eigen::Vector2d(f.var_east, f.var_north).asDiagonal(), lever);
      if (!r.accepted) {
        ++report.fixes_rejected_gate;
        report.rejected.push_back(
            {f.stamp, r.innovation.norm(), std::sqrt(0.5 * (f.var_east + f.var_north))});
        if (++rejected_in_a_row < options.restart_after_rejections) continue;
        // Rejected that many times in a row: the prediction, not the fixes, has gone wrong. Restart on the
        // last fix, keeping the heading (its uncertainty at least the initial one).
        Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
        P(0, 0) = f.var_east;
        P(1, 1) = f.var_north;
        P(2, 2) = std::max(filter.pose_covariance()(2, 2), options.initial_covariance(2, 2));
        filter.initialize(car_pose_at_antenna(f.antenna, filter.pose().yaw, lever), P);
        ++report.restarts;
      }
      rejected_in_a_row = 0;
      ++report.fixes_used;
      if (f.stamp - last_used > options.dropout_threshold_s) report.dropouts.push_back({last_used, f.stamp});
      last_used = f.stamp;
    }
    advance(step.stamp1);
    record(step.stamp1);
  }
  if (t_end - last_used > options.dropout_threshold_s) report.dropouts.push_back({last_used, t_end});

  out.trajectory = Trajectory(std::move(poses), std::move(covariances));
  out.final_speed_scale = filter.speed_scale();
  out.final_gyro_bias = filter.gyro_bias();
  return out;
}

}  // namespace perennial::filter
