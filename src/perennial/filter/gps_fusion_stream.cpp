#include "perennial/filter/gps_fusion_stream.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "perennial/core/error.hpp"

namespace perennial::filter {
namespace {

using Quality = sensor::GpsFix::Quality;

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
// (GPS) and in the odometry frame (o0, o1: the odometry poses at the fixes), gives the rotation between
// the frames; this stays right when the car turns between the fixes or the antenna is off the car origin.
struct InitialPose {
  Pose2 pose;
  Eigen::Matrix3d covariance;
};

std::optional<InitialPose> initial_pose_from_fixes(const GpsLocalFix& f0, const GpsLocalFix& f1,
                                                   const std::optional<Pose2>& o0,
                                                   const std::optional<Pose2>& o1,
                                                   const GpsFusionOptions& options) {
  const Vec2 d_world{f1.antenna.x - f0.antenna.x, f1.antenna.y - f0.antenna.y};
  const double dist_world = std::hypot(d_world.x, d_world.y);
  if (dist_world <= options.init_min_distance_m) return std::nullopt;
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

bool far_enough(const GpsLocalFix& f0, const GpsLocalFix& f1, const GpsFusionOptions& options) {
  return std::hypot(f1.antenna.x - f0.antenna.x, f1.antenna.y - f0.antenna.y) > options.init_min_distance_m;
}

}  // namespace

std::vector<GpsLocalFix> usable_gps_fixes(std::span<const sensor::GpsFix> fixes,
                                          const Georeference& georeference, const GpsFusionOptions& options,
                                          double t_begin, std::optional<double> t_end,
                                          GpsFusionReport& report) {
  std::vector<GpsLocalFix> local;
  report.fixes_total = fixes.size();
  report.fixes_rejected_quality = 0;
  report.fixes_outside_odometry = 0;
  const double end = t_end.value_or(std::numeric_limits<double>::infinity());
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
    if (f.stamp < t_begin || f.stamp > end) {
      ++report.fixes_outside_odometry;
      continue;
    }
    if (t_end && (!std::isfinite(f.sigma_east_m) || !std::isfinite(f.sigma_north_m)))
      throw InputError(fmt::format("GPS: non-finite sigma in fix {} at t={:.6f} s", i, f.stamp));
    const EnuPoint e = georeference.to_local({f.latitude_deg, f.longitude_deg, f.altitude_m});
    const double se = std::max(options.min_sigma_m, options.sigma_scale * f.sigma_east_m);
    const double sn = std::max(options.min_sigma_m, options.sigma_scale * f.sigma_north_m);
    local.push_back({f.stamp, {e.east, e.north}, se * se, sn * sn});
  }
  return local;
}

GpsFusionStream::GpsFusionStream(std::vector<GpsLocalFix> fixes, const GpsFusionOptions& options)
    : fixes_(std::move(fixes)), options_(options), filter_(options.filter) {
  options_.validate();
}

void GpsFusionStream::record(double stamp) {
  output_.push_back({{stamp, filter_.pose()}, filter_.pose_covariance()});
}

void GpsFusionStream::start(const TimedPose& first) {
  started_ = true;
  t_now_ = first.stamp;
  if (options_.initial_pose) {
    filter_.initialize(*options_.initial_pose, options_.initial_covariance);
    record(first.stamp);
    report_.initialization_time = t_now_;
    last_used_ = t_now_;
    return;
  }
  odometry_.push(first);
  try_initialize();  // no fix: never_
}

void GpsFusionStream::add(const OdometryStep& step, const TimedPose& end) {
  if (filter_.initialized()) {
    process(step);
    return;
  }
  if (never_) return;
  odometry_.push(end);
  pending_.push_back(step);
  try_initialize();
}

void GpsFusionStream::try_initialize() {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  // The batch filter pairs fixes_[0] with fixes_[1], [2], ... and starts at the first pair that works;
  // a pair is decided here once the odometry has passed its second fix.
  if (!fixes_.empty() && !first_fix_odometry_ && odometry_.covers(fixes_[0].stamp))
    first_fix_odometry_ = odometry_.at(fixes_[0].stamp);
  while (first_fix_odometry_ && !filter_.initialized() && candidate_ < fixes_.size()) {
    const GpsLocalFix& f1 = fixes_[candidate_];
    if (far_enough(fixes_[0], f1, options_)) {
      if (!odometry_.covers(f1.stamp)) break;
      if (const auto init = initial_pose_from_fixes(fixes_[0], f1, *first_fix_odometry_,
                                                    odometry_.at(f1.stamp), options_)) {
        filter_.initialize(init->pose, init->covariance);
        t_now_ = f1.stamp;
        report_.fixes_before_initialization = candidate_;
        report_.fixes_used = 1;
        next_fix_ = candidate_ + 1;
      }
    }
    ++candidate_;
  }
  if (filter_.initialized()) {
    report_.initialization_time = t_now_;
    last_used_ = t_now_;
    odometry_ = TrajectoryWindow();
    std::deque<OdometryStep> steps;
    steps.swap(pending_);
    for (const OdometryStep& s : steps) process(s);
    return;
  }
  // A start can only come at a fix still to be decided: the steps (and odometry poses) that end before
  // it are not needed.
  const double keep_after = fixes_.empty()               ? kNever
                            : !first_fix_odometry_       ? fixes_[0].stamp
                            : candidate_ < fixes_.size() ? fixes_[candidate_].stamp
                                                         : kNever;
  while (!pending_.empty() && pending_.front().stamp1 <= keep_after) pending_.pop_front();
  if (keep_after < kNever) {
    odometry_.forget_before(keep_after);
  } else {
    never_ = true;  // no fix left to start on
    odometry_ = TrajectoryWindow();
  }
}

void GpsFusionStream::process(const OdometryStep& step) {
  if (step.stamp1 <= t_now_) return;
  double from = std::max(t_now_, step.stamp0);
  // The part of the step up to `to`: ds and dyaw are linear in time within a step.
  auto advance = [&](double to) {
    if (to <= from) return;
    const double fraction = (to - from) / step.dt();
    filter_.predict(fraction * step.ds, fraction * step.dyaw, to - from);
    from = to;
  };
  const Vec2 lever = options_.lever_arm_car;
  while (next_fix_ < fixes_.size() && fixes_[next_fix_].stamp <= step.stamp1) {
    const GpsLocalFix& f = fixes_[next_fix_++];
    advance(f.stamp);  // predict to the fix time exactly: at 10 m/s, 10 ms is 10 cm
    const PositionUpdate r =
        filter_.update_position(f.antenna, Eigen::Vector2d(f.var_east, f.var_north).asDiagonal(), lever);
    if (!r.accepted) {
      ++report_.fixes_rejected_gate;
      report_.rejected.push_back({f.stamp, r.innovation.norm(), std::sqrt(0.5 * (f.var_east + f.var_north))});
      if (++rejected_in_a_row_ < options_.restart_after_rejections) continue;
      // Rejected that many times in a row: the prediction, not the fixes, has gone wrong. Restart on the
      // last fix, keeping the heading (its uncertainty at least the initial one).
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      P(0, 0) = f.var_east;
      P(1, 1) = f.var_north;
      P(2, 2) = std::max(filter_.pose_covariance()(2, 2), options_.initial_covariance(2, 2));
      filter_.initialize(car_pose_at_antenna(f.antenna, filter_.pose().yaw, lever), P);
      ++report_.restarts;
    }
    rejected_in_a_row_ = 0;
    ++report_.fixes_used;
    if (f.stamp - last_used_ > options_.dropout_threshold_s)
      report_.dropouts.push_back({last_used_, f.stamp});
    last_used_ = f.stamp;
  }
  advance(step.stamp1);
  record(step.stamp1);
}

void GpsFusionStream::finish(double t_end) {
  if (!filter_.initialized() && started_ && !never_) {
    odometry_.close();
    try_initialize();
  }
  if (!filter_.initialized()) {
    const auto usable =
        std::count_if(fixes_.begin(), fixes_.end(), [&](const GpsLocalFix& f) { return f.stamp <= t_end; });
    throw InputError(
        fmt::format("GPS fusion: cannot initialize: no usable fix more than {} m from the first one ({} "
                    "usable fixes) and "
                    "no initial pose given",
                    options_.init_min_distance_m, usable));
  }
  if (t_end - last_used_ > options_.dropout_threshold_s) report_.dropouts.push_back({last_used_, t_end});
}

}  // namespace perennial::filter
