#pragma once
// The odometry + RTK-GPS filter of gps_odometry_fusion.hpp fed as a drive goes: odometry steps in, the
// filtered pose with its covariance at every step's end out, each fix used when the steps reach it. Its
// start needs a fix pair far enough apart, so it holds the steps since the pair's first candidate until
// then. fuse_gps_odometry() is this filter run over a whole drive; a streamed drive gets the same poses.
#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>
#include <span>
#include <vector>

#include "perennial/core/georeference.hpp"
#include "perennial/filter/gps_odometry_fusion.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/pose_filter.hpp"
#include "perennial/filter/trajectory_window.hpp"

namespace perennial::filter {

/// A fix the filter can use: the antenna in the local ENU frame [m] and its variances [m^2].
struct GpsLocalFix {
  double stamp = 0.0;
  Vec2 antenna;
  double var_east = 0.0;
  double var_north = 0.0;
};

/// The fixes of a drive the filter uses, with fuse_gps_odometry()'s checks in its order (InputError on a
/// non-finite or backwards fix; on a non-finite sigma of a usable fix inside the odometry) and its counts
/// into `report`. t_end absent (a drive still being read): every usable fix from t_begin on is kept, and
/// sigmas are checked when the call is made again with the odometry's end.
std::vector<GpsLocalFix> usable_gps_fixes(std::span<const sensor::GpsFix> fixes,
                                          const Georeference& georeference, const GpsFusionOptions& options,
                                          double t_begin, std::optional<double> t_end,
                                          GpsFusionReport& report);

class GpsFusionStream {
 public:
  /// `fixes`: usable_gps_fixes() of the drive, time-ordered (those after the odometry's end are not used).
  GpsFusionStream(std::vector<GpsLocalFix> fixes, const GpsFusionOptions& options);

  /// The odometry in order: its first pose (at the first wheel stamp), then every step with its end pose.
  void start(const TimedPose& first);
  void add(const OdometryStep& step, const TimedPose& end);
  /// The odometry ended at t_end. Throws InputError, as fuse_gps_odometry(), when the filter could not
  /// start (no initial pose given and no fix pair far enough apart).
  void finish(double t_end);

  struct Output {
    TimedPose pose;
    Eigen::Matrix3d covariance;
  };
  /// The poses filtered since the last clear_output(), in time order.
  [[nodiscard]] const std::vector<Output>& output() const { return output_; }
  void clear_output() { output_.clear(); }
  [[nodiscard]] const GpsFusionReport& report() const { return report_; }
  [[nodiscard]] bool initialized() const { return filter_.initialized(); }
  [[nodiscard]] double speed_scale() const { return filter_.speed_scale(); }
  [[nodiscard]] double gyro_bias() const { return filter_.gyro_bias(); }
  /// Steps held while waiting for the start (bounded by the time between the candidate fixes).
  [[nodiscard]] std::size_t steps_held() const { return pending_.size(); }

 private:
  void try_initialize();
  void process(const OdometryStep& step);
  void record(double stamp);

  std::vector<GpsLocalFix> fixes_;
  GpsFusionOptions options_;
  GpsFusionReport report_;
  PoseFilter filter_;
  TrajectoryWindow odometry_;                               // until the start: the fixes' odometry poses
  std::optional<std::optional<Pose2>> first_fix_odometry_;  // odometry at fixes_[0], once known
  std::size_t candidate_ = 1;                               // the next fix to pair with fixes_[0]
  std::deque<OdometryStep> pending_;                        // steps not yet filtered (before the start)
  std::size_t next_fix_ = 0;
  double t_now_ = 0.0;
  double last_used_ = 0.0;
  std::size_t rejected_in_a_row_ = 0;
  bool started_ = false;  // start() called
  bool never_ = false;    // every fix decided without a start: nothing more to hold
  std::vector<Output> output_;
};

}  // namespace perennial::filter
