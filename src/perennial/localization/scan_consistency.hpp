#pragma once
// Do two consecutive matches agree with the scans themselves? (integrity evidence, beyond the paper.)
// Two map matches a fraction of a second apart imply a motion of the car between them; placed by that
// motion, the later scan must fall on the earlier one, whatever the map holds. When the map matcher keeps
// explaining the scans at a stale pose (a kidnapping: the car was carried, the odometry says it stood still,
// and the lot's rows look alike every ~20 m, so the map alone cannot tell), the implied motion is wrong and
// the two scans do not overlap (levels measured on the simulated lot: docs/tuning.md).
#include <cstdint>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/core/pose2.hpp"

namespace perennial::localization {

struct ScanConsistencyOptions {
  double cell_m = 0.10;       ///< grid of the earlier scan's points (the map's cell size)
  int tolerance_cells = 1;    ///< a later point within this many cells of an earlier one counts as on it
  double max_range_m = 40.0;  ///< earlier points farther than this from its car are not kept
};

/// The earlier scan of a pair, rasterised once in its own car frame.
class ScanFootprint {
 public:
  explicit ScanFootprint(const ScanConsistencyOptions& options = {});
  /// Makes `points_car` the earlier scan (the grid is kept between scans: only its marked cells are reset).
  void assign(const std::vector<Point2f>& points_car);
  void clear();

  /// Share of `points_car` (the later scan, in its car frame) that land on the earlier scan when the later
  /// car pose is `later_in_earlier` in the earlier car frame. Only points that fall inside the earlier
  /// scan's reach count in the denominator (new ground entering the view is not a disagreement); 0 when
  /// none does.
  [[nodiscard]] double overlap(const std::vector<Point2f>& points_car, const Pose2& later_in_earlier) const;
  [[nodiscard]] bool empty() const { return marked_.empty(); }

 private:
  ScanConsistencyOptions options_;
  int half_ = 0;                       ///< grid is (2 half_ + 1)^2 cells centred on the car
  std::vector<std::uint8_t> cells_;    ///< 1: an earlier point within tolerance
  std::vector<std::uint32_t> marked_;  ///< indices of the cells set to 1
};

}  // namespace perennial::localization
