#pragma once
// Ground truth of the paper (section III-C): the Kalman filter predicted by odometry at 50 Hz and updated
// by the RTK-GPS antenna position at 1 Hz. Its output (pose + covariance at every odometry stamp) is the
// reference of the localization errors, and its position variance sigma^2_g is what the map-building
// relaxation weighs the GPS path with (section IV).
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perennial/core/georeference.hpp"
#include "perennial/core/pose2.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/pose_filter.hpp"
#include "perennial/filter/timed_pose.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/sensor/measurements.hpp"

namespace perennial::filter {

/// The filter of the fusion: PoseFilterOptions with a chi-square gate on the fixes. A fix outside 5.3 sigma
/// of the prediction (probability 1e-6 for a right one) is an outlier -- multipath, a receiver glitch, a
/// corrupted record -- not a correction: taken, one fix kilometres off puts the whole path there.
PoseFilterOptions gps_fusion_filter_defaults();

struct GpsFusionOptions {
  OdometryOptions odometry{};
  PoseFilterOptions filter = gps_fusion_filter_defaults();
  /// Fixes rejected in a row by the gate after which the filter restarts on the fixes: then the
  /// prediction, not the fixes, is what went wrong (odometry drift over a long dropout).
  std::size_t restart_after_rejections = 5;
  /// Antenna position in the car frame [m] (x forward, y left), from the vehicle calibration.
  Vec2 lever_arm_car{};
  /// Use only RTK fixed and RTK float fixes (single / DGPS fixes are metres off, not centimetres).
  bool rtk_only = true;
  /// Floor on the horizontal sigma of a fix [m]: receivers report optimistic sigmas when fixed.
  double min_sigma_m = 0.01;
  /// Factor on the receiver's sigmas [-].
  double sigma_scale = 1.0;
  /// Start pose at the first odometry stamp. Without it the filter starts at the first fix that is more
  /// than init_min_distance_m from the first usable one, with the heading from their displacement.
  std::optional<Pose2> initial_pose;
  Eigen::Matrix3d initial_covariance = Eigen::Vector3d(0.1 * 0.1, 0.1 * 0.1, 0.05 * 0.05).asDiagonal();
  double init_min_distance_m = 1.0;
  /// Floor on the initial heading sigma from two fixes [rad] (odometry error between them).
  double init_heading_sigma_floor_rad = 0.01;
  /// An interval longer than this without a used fix is reported as a GPS dropout [s] (fixes come at 1 Hz).
  double dropout_threshold_s = 2.0;

  /// Throws perennial::OptionsError when a value is out of range (also validates the nested options).
  void validate() const;
};

struct GpsFusionReport {
  std::size_t fixes_total = 0;
  std::size_t fixes_used = 0;              ///< accepted updates (+ the fix that initialized the filter)
  std::size_t fixes_rejected_quality = 0;  ///< not RTK fixed / float (with rtk_only)
  std::size_t fixes_rejected_gate = 0;     ///< rejected by the filter's chi-square gate
  /// The gated fixes: when, and how far from the filter's antenna position [m].
  struct RejectedFix {
    double stamp = 0.0;
    double distance_m = 0.0;
    double sigma_m = 0.0;  ///< the fix's own (per-axis mean)
  };
  std::vector<RejectedFix> rejected;
  std::size_t restarts = 0;  ///< times the filter restarted on the fixes (restart_after_rejections)
  std::size_t fixes_outside_odometry = 0;       ///< before the first or after the last odometry stamp
  std::size_t fixes_before_initialization = 0;  ///< usable fixes before the filter started
  double initialization_time = 0.0;             ///< stamp at which the filter started [s]
  std::vector<TimeGap> dropouts;                ///< intervals > dropout_threshold_s without a used fix
  OdometryReport odometry;
};

/// One line per fact worth a warning in the report: the gated fixes (the first few of them) and restarts.
std::vector<std::string> gps_fusion_warnings(const GpsFusionReport& report);

struct GpsFusionResult {
  /// The filtered car pose with its (x, y, yaw) covariance at every odometry stamp after initialization.
  Trajectory trajectory;
  /// Per pose: position variance sigma^2_g = (var_x + var_y) / 2 [m^2] (the per-axis mean, what the
  /// relaxation of the map building needs).
  std::vector<double> position_variance;
  double final_speed_scale = 1.0;  ///< estimated odometry distance scale factor at the end [-]
  double final_gyro_bias = 0.0;    ///< estimated residual gyro bias at the end [rad/s]
  GpsFusionReport report;
};

/// Runs the filter over a drive. Each stream must be time-ordered (perennial::InputError naming the
/// stream otherwise). Throws perennial::InputError when the filter cannot be initialized (no fix pair
/// far enough apart and no initial pose).
[[nodiscard]] GpsFusionResult fuse_gps_odometry(std::span<const sensor::WheelSpeeds> wheels,
                                                std::span<const sensor::ImuSample> imu,
                                                std::span<const sensor::GpsFix> fixes,
                                                const Georeference& georeference,
                                                const GpsFusionOptions& options = {});

}  // namespace perennial::filter
