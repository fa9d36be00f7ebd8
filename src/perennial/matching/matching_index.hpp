#pragma once
// The matching index of an occupancy vector placed at a pose on the sub-map (paper eq. 1):
//
//   match = 0.5 + 1 / (2 (N_a + alpha N_b)) * ( sum_i f(occ_i) + alpha sum_j f(occ_j) ),
//   f(occ) = |occ/50 - 1| (occ/50 - 1)  in [-1, 1],
//
// i over the N_a points on cells not in the fixed mask, j over the N_b points on fixed cells; alpha > 1
// weighs fixed structures more. alpha = 0 is the paper's unmasked case: the mask is ignored and N_a holds
// every point. Points falling outside the sub-map count as unknown cells (occ = 50, f = 0) in N_a: they
// dilute the index instead of being dropped, so a pose cannot gain by pushing points off the map.
#include <cstdint>
#include <span>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/map/sub_map.hpp"

namespace perennial::matching {

struct MatchingIndexResult {
  double index = 0.5;  ///< eq. 1, in [0, 1]; 0.5 = no information
  int n_a = 0;         ///< points on non-fixed cells (all points when alpha = 0)
  int n_b = 0;         ///< points on fixed cells
  int n_outside = 0;   ///< points beyond the sub-map (counted in n_a as unknown)
};

/// f(occ) of eq. 1, times 2500 so it is an exact integer in [-2500, 2500].
constexpr int scaled_match_term(int occupancy) { return (occupancy >= 50 ? 1 : -1) * (occupancy - 50) * (occupancy - 50); }

/// Plain reference implementation: each point transformed by T_map_car and looked up. Slow and obvious.
MatchingIndexResult matching_index_reference(const map::SubMap& map, std::span<const Point2f> points_car,
                                             const Pose2& T_map_car, double alpha);

/// Fast evaluation of many poses (paper section V: the occupancy vector placed at random poses).
/// The points are rotated once per yaw; each translation is then an integer cell offset into the sub-map,
/// so a point-pose costs one byte load and one table lookup. Translations are on the cell lattice: the pose
/// (cell_x * resolution, cell_y * resolution, yaw) in the map frame.
class MatchingIndexEvaluator {
 public:
  MatchingIndexEvaluator(const map::SubMap& map, double alpha);

  /// Rotates the occupancy vector by `yaw` (done once for all translations of that yaw).
  void set_rotation(std::span<const Point2f> points_car, double yaw);
  /// The index at the lattice translation whose position is the corner of global cell (cell_x, cell_y).
  [[nodiscard]] MatchingIndexResult evaluate(std::int64_t cell_x, std::int64_t cell_y) const;
  [[nodiscard]] double yaw() const { return yaw_; }
  [[nodiscard]] const map::SubMap& sub_map() const { return map_; }

 private:
  [[nodiscard]] MatchingIndexResult finish(std::int64_t sum_all, std::uint64_t fixed_packed, int n) const;
  [[nodiscard]] MatchingIndexResult evaluate_checked(std::int64_t dx, std::int64_t dy) const;

  const map::SubMap& map_;
  double alpha_;
  // Per cell code: f * 2500, and for fixed cells (f * 2500 + 2500) | (1 << 32) (sum of both, count).
  std::int32_t term_[256];
  std::uint64_t fixed_term_[256];
  // The rotated points as cell offsets (dx, dy) and as a linear offset into the sub-map.
  std::vector<std::int32_t> cell_dx_, cell_dy_;
  std::vector<std::int64_t> linear_;
  std::int64_t min_dx_ = 0, max_dx_ = 0, min_dy_ = 0, max_dy_ = 0;
  double yaw_ = 0.0;
};

}  // namespace perennial::matching
