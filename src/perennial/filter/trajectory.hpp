#pragma once
// A time-ordered sequence of stamped car poses (+ optional covariance), looked up at any time by
// interpolation. Used for the ground truth (50 Hz), the localization output and the benchmark poses; the
// map builder interpolates it to the time of each scan (paper section IV).
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/filter/timed_pose.hpp"

namespace perennial::filter {

/// What at() does outside [start_time, end_time].
enum class Extrapolation {
  kNone,   ///< std::nullopt
  kClamp,  ///< the first / last pose
};

class Trajectory {
 public:
  Trajectory() = default;
  /// Stamps must be finite and strictly increasing, covariances empty or one per pose
  /// (perennial::InputError otherwise). Use build_trajectory() for unordered rows.
  explicit Trajectory(std::vector<TimedPose> poses, std::vector<Eigen::Matrix3d> covariances = {});

  [[nodiscard]] std::size_t size() const { return poses_.size(); }
  [[nodiscard]] bool empty() const { return poses_.empty(); }
  [[nodiscard]] const TimedPose& operator[](std::size_t i) const { return poses_[i]; }
  [[nodiscard]] const std::vector<TimedPose>& poses() const { return poses_; }
  [[nodiscard]] bool has_covariance() const { return !covariances_.empty(); }
  [[nodiscard]] const std::vector<Eigen::Matrix3d>& covariances() const { return covariances_; }
  /// Stamps of the first and last pose (the trajectory must not be empty).
  [[nodiscard]] double start_time() const { return poses_.front().stamp; }
  [[nodiscard]] double end_time() const { return poses_.back().stamp; }

  /// Where t falls: poses[lower].stamp <= t <= poses[upper].stamp, u the fraction in [0, 1]
  /// (lower == upper when t hits the last stamp). std::nullopt outside the range.
  struct Bracket {
    std::size_t lower = 0;
    std::size_t upper = 0;
    double u = 0.0;
  };
  [[nodiscard]] std::optional<Bracket> bracket(double t) const;
  /// Index of the pose nearest to t if it is within tolerance_s.
  [[nodiscard]] std::optional<std::size_t> find(double t, double tolerance_s) const;
  /// Pose at t: linear in position, shortest arc in yaw.
  [[nodiscard]] std::optional<Pose2> at(double t, Extrapolation extrapolation = Extrapolation::kNone) const;
  /// Covariance at t, linear between the neighbours (std::nullopt without covariances or outside).
  [[nodiscard]] std::optional<Eigen::Matrix3d> covariance_at(
      double t, Extrapolation extrapolation = Extrapolation::kNone) const;

 private:
  [[nodiscard]] std::optional<Bracket> bracket_or_clamp(double t, Extrapolation extrapolation) const;
  std::vector<TimedPose> poses_;
  std::vector<Eigen::Matrix3d> covariances_;
};

/// A row of an unordered input (a file, a merge of logs).
struct TrajectoryRow {
  double stamp = 0.0;
  Pose2 pose{};
  std::optional<Eigen::Matrix3d> covariance;  ///< all rows have one, or none has
};

struct TrajectoryBuildOptions {
  /// Rows whose stamps differ by at most this are the same instant: the first one in input order is kept [s].
  double duplicate_tolerance_s = 1e-6;
  /// Intervals between consecutive kept poses longer than this are reported as gaps [s].
  double gap_threshold_s = 0.5;
};

struct TrajectoryBuildReport {
  std::size_t input_rows = 0;
  std::size_t kept = 0;
  std::size_t out_of_order = 0;  ///< rows stamped earlier than the row before them in the input
  std::size_t duplicates = 0;    ///< rows dropped as repeats of an earlier stamp
  std::vector<TimeGap> gaps;     ///< intervals > gap_threshold_s
};

struct BuiltTrajectory {
  Trajectory trajectory;
  TrajectoryBuildReport report;
};

/// Sorts by stamp (stable), drops duplicates, reports gaps. Throws perennial::InputError on a non-finite
/// row (naming its index) or when only some rows have a covariance.
[[nodiscard]] BuiltTrajectory build_trajectory(std::vector<TrajectoryRow> rows,
                                               const TrajectoryBuildOptions& options = {});
[[nodiscard]] BuiltTrajectory build_trajectory(const std::vector<TimedPose>& rows,
                                               const TrajectoryBuildOptions& options = {});

}  // namespace perennial::filter
