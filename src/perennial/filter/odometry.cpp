#include "perennial/filter/odometry.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::filter {

void OdometryOptions::validate() const {
  if (!(track_width_m > 0.0))
    throw OptionsError(fmt::format("odometry: track_width_m must be > 0, got {}", track_width_m));
  if (!(max_gap_s > 0.0))
    throw OptionsError(fmt::format("odometry: max_gap_s must be > 0, got {}", max_gap_s));
  if (!std::isfinite(gyro_bias_rad_s)) throw OptionsError("odometry: gyro_bias_rad_s must be finite");
  if (!(max_wheel_speed_mps > 0.0) || !(max_yaw_rate_rad_s > 0.0))
    throw OptionsError("odometry: max_wheel_speed_mps and max_yaw_rate_rad_s must be > 0");
}

double forward_speed(const sensor::WheelSpeeds& w, const OdometryOptions& options) {
  switch (options.speed_source) {
    case OdometryOptions::SpeedSource::kFrontMean:
      return 0.5 * (w.front_left + w.front_right);
    case OdometryOptions::SpeedSource::kAllMean:
      return 0.25 * (w.front_left + w.front_right + w.rear_left + w.rear_right);
    case OdometryOptions::SpeedSource::kRearMean:
      break;
  }
  return 0.5 * (w.rear_left + w.rear_right);
}

OdometryIntegrator::OdometryIntegrator(const OdometryOptions& options, const Pose2& initial_pose)
    : options_(options), initial_pose_(initial_pose) {
  options_.validate();
}

void OdometryIntegrator::add(const sensor::ImuSample& s) {
  if (!std::isfinite(s.stamp) || !std::isfinite(s.gyro_z))
    throw InputError(fmt::format("IMU: non-finite sample at t={:.6f} s", s.stamp));
  if (std::abs(s.gyro_z) > options_.max_yaw_rate_rad_s)
    throw InputError(fmt::format("IMU: yaw rate {:.4g} rad/s at t={:.6f} s is beyond any car's ({} rad/s)",
                                 s.gyro_z, s.stamp, options_.max_yaw_rate_rad_s));
  if (have_last_imu_) {
    if (s.stamp < last_imu_stamp_)
      throw InputError(
          fmt::format("IMU: timestamp goes backwards at t={:.6f} s (previous sample at t={:.6f} s)", s.stamp,
                      last_imu_stamp_));
    if (s.stamp == last_imu_stamp_) {
      ++report_.duplicate_imu_stamps;
      return;
    }
    if (s.stamp - last_imu_stamp_ > options_.max_gap_s)
      report_.imu_gaps.push_back({last_imu_stamp_, s.stamp});
  }
  have_last_imu_ = true;
  last_imu_stamp_ = s.stamp;
  ++report_.imu_samples;
  gyro_.push_back({s.stamp, s.gyro_z - options_.gyro_bias_rad_s});
  process_ready(false);
}

void OdometryIntegrator::add(const sensor::WheelSpeeds& w) {
  if (!std::isfinite(w.stamp) || !std::isfinite(w.front_left) || !std::isfinite(w.front_right) ||
      !std::isfinite(w.rear_left) || !std::isfinite(w.rear_right))
    throw InputError(fmt::format("wheel speeds: non-finite sample at t={:.6f} s", w.stamp));
  for (const double v : {w.front_left, w.front_right, w.rear_left, w.rear_right})
    if (std::abs(v) > options_.max_wheel_speed_mps)
      throw InputError(fmt::format("wheel speeds: {:.4g} m/s at t={:.6f} s is beyond any car's ({} m/s)", v,
                                   w.stamp, options_.max_wheel_speed_mps));
  if (have_last_wheel_) {
    if (w.stamp < last_wheel_stamp_)
      throw InputError(
          fmt::format("wheel speeds: timestamp goes backwards at t={:.6f} s (previous sample at t={:.6f} s)",
                      w.stamp, last_wheel_stamp_));
    if (w.stamp == last_wheel_stamp_) {
      ++report_.duplicate_wheel_stamps;
      return;
    }
    if (w.stamp - last_wheel_stamp_ > options_.max_gap_s)
      report_.wheel_gaps.push_back({last_wheel_stamp_, w.stamp});
  }
  have_last_wheel_ = true;
  last_wheel_stamp_ = w.stamp;
  ++report_.wheel_samples;
  pending_.push_back(
      {{w.stamp, forward_speed(w, options_)}, (w.rear_right - w.rear_left) / options_.track_width_m});
  process_ready(false);
}

void OdometryIntegrator::finish() { process_ready(true); }

void OdometryIntegrator::forget_integrated() {
  steps_.clear();
  if (poses_.size() > 1) poses_.erase(poses_.begin(), poses_.end() - 1);
}

void OdometryIntegrator::process_ready(bool force) {
  const bool use_gyro = options_.yaw_rate_source == OdometryOptions::YawRateSource::kGyro;
  while (!pending_.empty()) {
    const PendingWheel next = pending_.front();
    if (!started_) {  // the first wheel sample only fixes the start time of the odometry
      started_ = true;
      last_speed_ = next.speed;
      last_wheel_yaw_rate_ = next.wheel_yaw_rate;
      poses_.push_back({next.speed.stamp, initial_pose_});
      pending_.pop_front();
      continue;
    }
    const bool gyro_ready = !use_gyro || (!gyro_.empty() && gyro_.back().stamp >= next.speed.stamp);
    // Waiting longer than a gap for the gyro means it has dropped out: hold its last rate instead.
    const bool waited_too_long = last_wheel_stamp_ - next.speed.stamp > options_.max_gap_s;
    if (!gyro_ready && !force && !waited_too_long) break;
    if (!gyro_ready) ++report_.steps_without_gyro;
    step_to(next.speed, next.wheel_yaw_rate);
    pending_.pop_front();
  }
}

void OdometryIntegrator::step_to(const Rate& speed, double wheel_yaw_rate) {
  const double a = last_speed_.stamp, b = speed.stamp, dt = b - a;
  OdometryStep step;
  step.stamp0 = a;
  step.stamp1 = b;
  step.ds = 0.5 * (last_speed_.value + speed.value) * dt;  // exact for a speed linear between samples
  step.bridged = dt > options_.max_gap_s;
  step.dyaw = options_.yaw_rate_source == OdometryOptions::YawRateSource::kGyro
                  ? gyro_integral(a, b)
                  : 0.5 * (last_wheel_yaw_rate_ + wheel_yaw_rate) * dt;
  // Midpoint integration: translate along the heading at the middle of the step (second order in dyaw).
  const Pose2& p = poses_.back().pose;
  const double yaw_mid = p.yaw + 0.5 * step.dyaw;
  poses_.push_back({b,
                    {p.x + step.ds * std::cos(yaw_mid), p.y + step.ds * std::sin(yaw_mid),
                     normalize_angle(p.yaw + step.dyaw)}});
  steps_.push_back(step);
  last_speed_ = speed;
  last_wheel_yaw_rate_ = wheel_yaw_rate;
  // Keep the last gyro sample at or before b: the next step interpolates from it.
  while (gyro_.size() >= 2 && gyro_[1].stamp <= b) gyro_.pop_front();
}

double OdometryIntegrator::gyro_rate_at(double t) const {
  if (gyro_.empty()) return 0.0;
  if (t <= gyro_.front().stamp) return gyro_.front().value;
  if (t >= gyro_.back().stamp) return gyro_.back().value;
  const auto it =
      std::upper_bound(gyro_.begin(), gyro_.end(), t, [](double v, const Rate& r) { return v < r.stamp; });
  const Rate& r1 = *it;
  const Rate& r0 = *(it - 1);
  const double u = (t - r0.stamp) / (r1.stamp - r0.stamp);
  return r0.value + u * (r1.value - r0.value);
}

// The rate is piecewise linear between samples (held constant outside them), so the trapezoid rule over
// the interval ends and the samples inside it is its exact integral.
double OdometryIntegrator::gyro_integral(double a, double b) const {
  if (gyro_.empty()) return 0.0;
  double t_prev = a, r_prev = gyro_rate_at(a), sum = 0.0;
  for (const Rate& r : gyro_) {
    if (r.stamp <= a) continue;
    if (r.stamp >= b) break;
    sum += 0.5 * (r_prev + r.value) * (r.stamp - t_prev);
    t_prev = r.stamp;
    r_prev = r.value;
  }
  return sum + 0.5 * (r_prev + gyro_rate_at(b)) * (b - t_prev);
}

OdometryResult integrate_odometry(std::span<const sensor::WheelSpeeds> wheels,
                                  std::span<const sensor::ImuSample> imu, const OdometryOptions& options,
                                  const Pose2& initial_pose) {
  OdometryIntegrator integrator(options, initial_pose);
  std::size_t i = 0, j = 0;
  while (i < wheels.size() || j < imu.size()) {
    // On equal stamps the IMU goes first, so the wheel step to that stamp finds the gyro ready.
    if (j < imu.size() && (i >= wheels.size() || imu[j].stamp <= wheels[i].stamp)) {
      integrator.add(imu[j++]);
    } else {
      integrator.add(wheels[i++]);
    }
  }
  integrator.finish();
  return {integrator.steps(), integrator.poses(), integrator.report()};
}

OdometryIncrement increment_between(std::span<const OdometryStep> steps, double t0, double t1) {
  if (t1 < t0) throw OptionsError(fmt::format("increment_between: t1={:.6f} is before t0={:.6f}", t1, t0));
  OdometryIncrement inc;
  inc.dt = t1 - t0;
  auto it = std::upper_bound(steps.begin(), steps.end(), t0,
                             [](double t, const OdometryStep& s) { return t < s.stamp1; });
  for (; it != steps.end() && it->stamp0 < t1; ++it) {
    const double lo = std::max(t0, it->stamp0), hi = std::min(t1, it->stamp1);
    if (hi <= lo) continue;
    const double fraction = (hi - lo) / it->dt();
    inc.ds += fraction * it->ds;
    inc.dyaw += fraction * it->dyaw;
    if (it->bridged) {
      inc.bridged_s += hi - lo;
      inc.longest_bridged_step_s = std::max(inc.longest_bridged_step_s, it->dt());
    }
  }
  return inc;
}

}  // namespace perennial::filter
