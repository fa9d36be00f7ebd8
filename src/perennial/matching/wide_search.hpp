#pragma once
// The wide search of a lost localizer (beyond the paper): the occupancy vector is scored exhaustively over
// a disc of translations and a range of headings, then the best distinct poses are refined by the normal
// scan matcher. The coarse pass runs on a copy of the sub-map max-pooled over 3x3 cells, so a lattice of
// 0.2 m and 1 deg cannot step over a peak that is one cell wide on the real map (the idea of
// Cartographer's precomputation grids, with one level). The distinct runner-up tells how unique the
// answer is: a parking lot has rows that look alike.
#include <random>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/matching/scan_matcher.hpp"

namespace perennial::matching {

struct WideSearchOptions {
  double radius_m = 10.0;                        ///< translations within this of the centre [m]
  double yaw_half_range_rad = 3.14159265358979;  ///< headings within +- this of the centre (pi: any)
  double coarse_step_m = 0.2;                    ///< translation stride of the coarse pass [m]
  double coarse_yaw_step_rad = 0.0174533;        ///< heading stride of the coarse pass (1 deg)
  std::size_t max_points = 300;                  ///< points of the coarse pass (evenly thinned)
  int candidates = 6;                            ///< best distinct coarse poses refined
  int coarse_keep = 400;                         ///< coarse poses kept before non-maximum suppression
  double distinct_m = 1.0;                       ///< poses farther apart than this are distinct answers [m]
  double distinct_yaw_rad = 0.0872665;           ///< ... or turned more than this (5 deg)
  void validate() const;
};

struct WideSearchResult {
  MatchResult best;              ///< the refined best pose (best.accepted: eq. 1 over the threshold)
  bool found = false;            ///< some pose was scored
  double runner_up_index = 0.0;  ///< refined index of the best pose distinct from `best` (0 if none)
  Pose2 runner_up;
  long long coarse_evaluations = 0;
};

/// Searches around (center, center_yaw) on `sub_map`, which must hold the disc of radius_m plus the
/// scan's range. `matcher` refines the candidates (its alpha and threshold are used).
WideSearchResult wide_search(const map::SubMap& sub_map, const OccupancyVector& scan, Vec2 center,
                             double center_yaw, const WideSearchOptions& options, const ScanMatcher& matcher,
                             std::mt19937_64& rng);

/// The sub-map max-pooled over 3x3 cells (occupancy max, fixed bit or): the coarse pass's map.
map::SubMap max_pooled(const map::SubMap& sub_map);

}  // namespace perennial::matching
