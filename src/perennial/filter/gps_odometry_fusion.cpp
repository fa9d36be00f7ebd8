#include "perennial/filter/gps_odometry_fusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"
#include "perennial/filter/gps_fusion_stream.hpp"

namespace perennial::filter {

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
  const OdometryResult odo = integrate_odometry(wheels, imu, options.odometry);
  if (odo.steps.empty()) throw InputError("GPS fusion: fewer than two wheel-speed samples, no odometry");
  const Trajectory odometry(odo.poses);  // checks the poses
  const double t_end = odometry.end_time();
  GpsFusionReport counts;
  GpsFusionStream stream(usable_gps_fixes(fixes, georeference, options, odometry.start_time(), t_end, counts),
                         options);
  std::vector<TimedPose> poses;
  std::vector<Eigen::Matrix3d> covariances;
  const auto take = [&] {
    for (const GpsFusionStream::Output& o : stream.output()) {
      poses.push_back(o.pose);
      covariances.push_back(o.covariance);
      out.position_variance.push_back(0.5 * (o.covariance(0, 0) + o.covariance(1, 1)));
    }
    stream.clear_output();
  };
  stream.start(odo.poses.front());
  for (std::size_t i = 0; i < odo.steps.size(); ++i) {
    stream.add(odo.steps[i], odo.poses[i + 1]);
    take();
  }
  stream.finish(t_end);
  take();
  out.report = stream.report();
  out.report.fixes_total = counts.fixes_total;
  out.report.fixes_rejected_quality = counts.fixes_rejected_quality;
  out.report.fixes_outside_odometry = counts.fixes_outside_odometry;
  out.report.odometry = odo.report;
  out.trajectory = Trajectory(std::move(poses), std::move(covariances));
  out.final_speed_scale = stream.speed_scale();
  out.final_gyro_bias = stream.gyro_bias();
  return out;
}

}  // namespace perennial::filter
