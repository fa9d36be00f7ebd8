#pragma once
// Map matching of one occupancy vector (paper section V): the vector is placed at N random poses drawn
// from a Gaussian around the predicted pose, each pose gets the matching index (eq. 1) and the best is
// kept. Beyond the paper, the best sample is then climbed to the local maximum of the pose lattice and
// refined below the cell size on the interpolated map (subcell_refiner.hpp), whose Hessian gives the
// measurement covariance (how fast the fit falls off around the best pose), not a constant.
#include <Eigen/Core>
#include <cstdint>
#include <random>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/matching/match_result.hpp"
#include "perennial/matching/matching_index.hpp"
#include "perennial/matching/subcell_refiner.hpp"

namespace perennial::matching {

struct ScanMatcherOptions {
  int num_poses = 300;                      ///< N random poses per match (paper: "a random number of poses")
  static constexpr int kMaxPoses = 100000;  ///< validate() refuses more
  double spread_scale = 3.0;                ///< search sigma = spread_scale * the predicted pose's sigma
  double min_sigma_xy_m = 0.10;             ///< floor of the search sigma in x and y [m]
  double max_sigma_xy_m = 1.50;             ///< ceiling [m]
  double min_sigma_yaw_rad = 0.005;         ///< floor of the search sigma in yaw [rad] (0.29 deg)
  double max_sigma_yaw_rad = 0.10;          ///< ceiling [rad] (5.7 deg)
  double yaw_step_rad = 0.0025;  ///< yaw lattice: samples share rotations (0.14 deg, 2.5 cm at 10 m)
  int max_climb_steps = 30;      ///< hill climbing on the lattice after sampling
  /// Climbs from the best samples lying apart (>3 cells or 10 yaw steps): one start alone can sit on the
  /// slope of a lesser peak (measured on a simulated scan: from a 0.18 m offset the best sample climbed to a
  /// peak 0.82 m away scoring 0.907 while the true one, 0.20 m from the prediction, scored 0.927).
  /// 1: the best sample only.
  int climb_starts = 3;
  /// Of the climbed peaks the one nearest the prediction is the answer unless another beats its index by
  /// this share. 0 (the highest peak wins) made a recovered localizer on a changed day jump between peaks
  /// 0.4 m apart scoring within 1-19 % of each other (0.6 m error for 9 s after a kidnapping, GPS recovery).
  /// Over 23 simulated days, with hit_guard_cells = 2 and 0.05: see README (experiment).
  double climb_switch_margin = 0.05;
  /// The random samples are scored on an even subset of at most this many of the scan's points (every
  /// k-th in firing order, so every laser and azimuth keeps its share); the climb from the best of them,
  /// the reported index (eq. 1) and the refinement use all the points. 0: the samples on all points too.
  /// Off by default: 1500 saved 9 % of case 4's localization time over 23 days but raised its mean lateral
  /// std from 4.66 to 5.25 cm and longitudinal from 4.40 to 4.99 cm (the learned mask's few fixed cells weigh
  /// a subset's ranking unevenly); day 1 with the hand-drawn mask was identical either way.
  int sample_points = 0;
  double alpha = 0.0;  ///< eq. 1 weight of fixed-mask cells; 0 = unmasked
  /// A match under this index feeds nothing to the filter. 0.5 is "no information", but a changed lot
  /// pulls the index of the right pose far below it (points on new cars fall on cells free in the map).
  /// Measured, day-1 map on a 98 %-full day: threshold 0.0 -> max error 0.19 m, 0.1 -> 0.37 m,
  /// 0.2 -> 0.78 m, 0.3 -> diverged; the filter's innovation gate guards against wrong matches.
  double acceptance_threshold = 0.10;
  SubcellRefinerOptions refiner;            ///< the refinement below the cell size
  double min_sigma_xy_result_m = 0.01;      ///< floor of the reported position sigma [m]
  double min_sigma_yaw_result_rad = 0.001;  ///< floor of the reported yaw sigma [rad]
  void validate() const;
};

class ScanMatcher {
 public:
  explicit ScanMatcher(ScanMatcherOptions options = {});
  [[nodiscard]] const ScanMatcherOptions& options() const { return options_; }

  /// Matches `scan` on `sub_map` around `predicted` (T_map_car) whose covariance sets the search spread.
  /// score: eq. 1 at the best lattice pose; accepted: score >= acceptance_threshold; refined: the sub-cell
  /// refinement converged; iterations: climb steps; second_best_score and detail as MatchResult says.
  MatchResult match(const map::SubMap& sub_map, const OccupancyVector& scan, const Pose2& predicted,
                    const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) const;

 private:
  ScanMatcherOptions options_;
};

}  // namespace perennial::matching
