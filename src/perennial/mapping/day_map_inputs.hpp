#pragma once
// A day folder's odometry, RTK filter and truth for build-map, read as the drive goes instead of up front
// (localization/day_stream.hpp does the same for localize). build-map scales the odometry by the speed
// scale the filter estimated at the end of the drive, so a first pass runs the odometry and the filter
// once (rows read one by one, nothing of them kept) for that scale, the filter's report and every CSV
// error before anything is written; the second pass runs them again alongside the scans, each trajectory
// held in a filter::TrajectoryWindow back to the oldest time a scan can still ask for. The answers are
// those of the trajectories built whole (build_trajectory() of the scaled odometry, fuse_gps_odometry()'s
// trajectory and position variances), bit for bit.
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "perennial/evaluation/statistics.hpp"
#include "perennial/filter/gps_fusion_stream.hpp"
#include "perennial/filter/gps_odometry_fusion.hpp"
#include "perennial/filter/trajectory_window.hpp"
#include "perennial/localization/odometry_feed.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"

namespace perennial::mapping {

class DayMapInputs {
 public:
  /// `fusion`: with the lever arm set. run_filter false (--poses): the odometry alone, unscaled. Throws
  /// InputError naming the file (CSV rows, no odometry, no usable fix, the filter unable to start).
  DayMapInputs(const sensor::DayDataset& day, const filter::GpsFusionOptions& fusion, bool run_filter,
               bool use_speed_scale);

  /// The fixes of gps.csv (1 Hz: kept whole, 64 bytes a fix), for the elastic chain.
  [[nodiscard]] const std::vector<sensor::GpsFix>& gps() const { return gps_; }
  [[nodiscard]] const filter::GpsFusionReport& fusion_report() const { return fusion_report_; }
  [[nodiscard]] double start_time() const { return t_begin_; }
  [[nodiscard]] double end_time() const { return t_end_; }

  /// The scaled odometry pose at t, clamped to its ends (as Trajectory::at with kClamp).
  Pose2 odometry_at(double t);
  /// The filter pose at t (none outside it) and its position variance, linear between the filter's poses
  /// (0 outside).
  std::optional<Pose2> geo_at(double t);
  double variance_at(double t);
  /// No later query is before t.
  void forget_before(double t);

  /// Position and yaw errors of `poses` (time order) against true_pose.csv, read again as they go; empty
  /// without a truth file.
  struct TruthErrors {
    std::optional<evaluation::Summary> position_m, yaw_rad;
  };
  [[nodiscard]] TruthErrors truth_errors(const std::vector<filter::TimedPose>& poses) const;

  /// What is held now, for checks that the memory does not grow with the drive.
  struct Held {
    std::size_t odometry_poses = 0, rtk_poses = 0, variances = 0, steps_waiting = 0;
  };
  [[nodiscard]] Held held() const;

 private:
  void first_pass(bool run_filter);
  void advance(double t);
  void drain();  // the second run of the filter: its new poses into rtk_
  void push_odometry(const filter::TimedPose& p);

  sensor::DayDataset day_;
  filter::GpsFusionOptions options_;
  std::vector<sensor::GpsFix> gps_;
  filter::GpsFusionReport fusion_report_;
  double scale_ = 1.0;
  double t_begin_ = 0.0, t_end_ = 0.0;
  bool has_truth_ = false;

  std::unique_ptr<localization::OdometryFeed> feed_;
  localization::OdometryFeed::Chunk chunk_;
  std::unique_ptr<filter::GpsFusionStream> fusion_;
  filter::TrajectoryWindow odometry_, rtk_;
  std::optional<double> last_odometry_stamp_;
  struct Variance {
    double stamp, value;
  };
  std::deque<Variance> variances_;  // beside rtk_'s poses: fuse_gps_odometry()'s position_variance
  bool variances_forgot_ = false;
  double floor_ = -std::numeric_limits<double>::infinity();
};

}  // namespace perennial::mapping
