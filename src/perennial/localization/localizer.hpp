#pragma once
// The localizer of the paper (section V), one scan at a time: odometry predicts the Kalman filter; after
// a distance or a time the occupancy vector is matched on the sub-map around the prediction and, when the
// matching index passes the threshold, the match updates the filter; every 5 m of accepted matching the
// map frame at the estimated pose updates the tiles (eq. 2), never while matches are being rejected.
// No file I/O here: the drive pipeline (drive.hpp) feeds it.
#include <random>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/localization/localizer_options.hpp"
#include "perennial/map/tile_cache.hpp"

namespace perennial::localization {

/// What happened at one scan.
struct ScanOutcome {
  double stamp = 0.0;
  Pose2 estimate;                   ///< filter pose after this scan
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  bool matched = false;             ///< a match was attempted at this scan
  bool accepted = false;            ///< ... and fed to the filter
  double index = 0.0;               ///< matching index of the best pose (0 when not matched)
  bool map_updated = false;
  std::size_t points = 0;           ///< occupancy vector points used
};

struct LocalizerCounters {
  std::size_t scans = 0;
  std::size_t matches = 0;
  std::size_t accepted = 0;
  std::size_t rejected_threshold = 0;  ///< index under the threshold
  std::size_t rejected_gate = 0;       ///< the filter's innovation gate refused the match
  std::size_t gate_yields = 0;         ///< times the gate yielded after gate_yield_after refusals
  std::size_t map_updates = 0;
  std::size_t cells_changed = 0;
  std::size_t longest_rejection_run = 0;  ///< most consecutive rejected matches
};

class Localizer {
 public:
  Localizer(map::TileCache& cache, const LocalizerOptions& options, const Pose2& initial_pose, double initial_stamp);

  /// Odometry since the previous call (distance, heading change, time).
  void predict(const filter::OdometryIncrement& increment);
  /// One revolution's occupancy vector (car frame, at `scan.stamp`, after predict() up to that time).
  ScanOutcome process(const OccupancyVector& scan);

  /// Time spent per stage [s] (occupancy vectors, sub-map assembly, matching, map update).
  struct StageTimes {
    double occupancy_vector = 0.0;
    double sub_map = 0.0;
    double matching = 0.0;
    double map_update = 0.0;
  };
  [[nodiscard]] const StageTimes& stage_times() const { return times_; }

  [[nodiscard]] Pose2 pose() const { return filter_.pose(); }
  [[nodiscard]] const filter::PoseFilter& filter() const { return filter_; }
  [[nodiscard]] const LocalizerCounters& counters() const { return counters_; }

 private:
  OccupancyVector thinned(const OccupancyVector& scan);

  map::TileCache& cache_;
  LocalizerOptions options_;
  matching::ScanMatcher matcher_;
  filter::PoseFilter filter_;
  std::mt19937_64 rng_;
  double last_match_stamp_;
  double distance_since_match_ = 0.0;
  double distance_since_update_ = 0.0;
  bool first_scan_ = true;
  std::size_t rejection_run_ = 0;
  std::size_t gated_run_ = 0;
  LocalizerCounters counters_;
  StageTimes times_;
};

}  // namespace perennial::localization
