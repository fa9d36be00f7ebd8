#include "perennial/matching/scan_matcher.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "perennial/core/error.hpp"
#include "perennial/matching/subcell_refiner.hpp"

namespace perennial::matching {

void ScanMatcherOptions::validate() const {
  if (num_poses < 1) throw OptionsError("scan matcher: num_poses must be >= 1");
  if (!(yaw_step_rad > 0.0)) throw OptionsError("scan matcher: yaw_step_rad must be > 0");
  if (!(min_sigma_xy_m > 0.0) || max_sigma_xy_m < min_sigma_xy_m)
    throw OptionsError("scan matcher: need 0 < min_sigma_xy_m <= max_sigma_xy_m");
  if (!(min_sigma_yaw_rad > 0.0) || max_sigma_yaw_rad < min_sigma_yaw_rad)
    throw OptionsError("scan matcher: need 0 < min_sigma_yaw_rad <= max_sigma_yaw_rad");
  if (alpha < 0.0) throw OptionsError("scan matcher: alpha must be >= 0");
}

ScanMatcher::ScanMatcher(ScanMatcherOptions options) : options_(options) { options_.validate(); }

namespace {

/// A pose on the lattice: translation in whole cells (global cell corner), yaw in whole yaw steps.
struct LatticeKey {
  std::int64_t x, y;
  std::int32_t k;
  bool operator==(const LatticeKey&) const = default;
};
struct LatticeKeyHash {
  std::size_t operator()(const LatticeKey& l) const noexcept {
    return std::hash<std::int64_t>{}(l.x * 73856093 ^ l.y * 19349663 ^ std::int64_t{l.k} * 83492791);
  }
};

/// Scores lattice poses, sharing one rotation per yaw step and memoizing results.
class LatticeScorer {
 public:
  LatticeScorer(const map::SubMap& map, const std::vector<Point2f>& points, double alpha, double yaw_step)
      : eval_(map, alpha), points_(points), yaw_step_(yaw_step) {}

  MatchingIndexResult score(const LatticeKey& key) {
    if (const auto it = cache_.find(key); it != cache_.end()) return it->second;
    if (!has_rotation_ || key.k != current_k_) {
      eval_.set_rotation(points_, key.k * yaw_step_);
      current_k_ = key.k;
      has_rotation_ = true;
    }
    const MatchingIndexResult r = eval_.evaluate(key.x, key.y);
    cache_.emplace(key, r);
    return r;
  }
  /// Scores a batch grouped by yaw so each rotation is done once.
  void score_all(std::vector<LatticeKey>& keys) {
    std::sort(keys.begin(), keys.end(), [](const LatticeKey& a, const LatticeKey& b) { return a.k < b.k; });
    for (const auto& k : keys) score(k);
  }
  [[nodiscard]] int evaluations() const { return static_cast<int>(cache_.size()); }

 private:
  MatchingIndexEvaluator eval_;
  const std::vector<Point2f>& points_;
  double yaw_step_;
  std::unordered_map<LatticeKey, MatchingIndexResult, LatticeKeyHash> cache_;
  std::int32_t current_k_ = 0;
  bool has_rotation_ = false;
};

}  // namespace

ScanMatch ScanMatcher::match(const map::SubMap& sub_map, const OccupancyVector& scan, const Pose2& predicted,
                             const Eigen::Matrix3d& predicted_covariance, std::mt19937_64& rng) const {
  const ScanMatcherOptions& o = options_;
  ScanMatch result;
  result.pose = predicted;
  result.covariance = predicted_covariance;
  if (scan.points.empty()) return result;
  const double res = sub_map.resolution();
  const double inv = sub_map.inverse_resolution();
  LatticeScorer scorer(sub_map, scan.points, o.alpha, o.yaw_step_rad);

  // 1. Gaussian samples around the prediction (paper section V), snapped to the lattice.
  const double sx = std::clamp(o.spread_scale * std::sqrt(std::max(predicted_covariance(0, 0), 0.0)), o.min_sigma_xy_m, o.max_sigma_xy_m);
  const double sy = std::clamp(o.spread_scale * std::sqrt(std::max(predicted_covariance(1, 1), 0.0)), o.min_sigma_xy_m, o.max_sigma_xy_m);
  const double syaw = std::clamp(o.spread_scale * std::sqrt(std::max(predicted_covariance(2, 2), 0.0)), o.min_sigma_yaw_rad, o.max_sigma_yaw_rad);
  std::normal_distribution<double> n01(0.0, 1.0);
  const auto snap = [&](double x, double y, double yaw) {
    return LatticeKey{static_cast<std::int64_t>(std::llround(x * inv)), static_cast<std::int64_t>(std::llround(y * inv)),
                      static_cast<std::int32_t>(std::lround(yaw / o.yaw_step_rad))};
  };
  std::vector<LatticeKey> samples;
  samples.reserve(static_cast<std::size_t>(o.num_poses) + 1);
  samples.push_back(snap(predicted.x, predicted.y, predicted.yaw));
  for (int i = 0; i < o.num_poses; ++i)
    samples.push_back(snap(predicted.x + sx * n01(rng), predicted.y + sy * n01(rng), predicted.yaw + syaw * n01(rng)));
  scorer.score_all(samples);
  LatticeKey best = samples.front();
  double best_index = -1.0;
  for (const auto& k : samples) {
    const double v = scorer.score(k).index;
    if (v > best_index) {
      best_index = v;
      best = k;
    }
  }

  // 2. Climb to the local maximum of the lattice (the samples are only as precise as their spacing).
  for (; result.climb_steps < o.max_climb_steps; ++result.climb_steps) {
    LatticeKey next = best;
    double next_index = best_index;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const LatticeKey k{best.x + dx, best.y + dy, best.k + dk};
          const double v = scorer.score(k).index;
          if (v > next_index + 1e-12) {
            next_index = v;
            next = k;
          }
        }
    if (next == best) break;
    best = next;
    best_index = next_index;
  }

  // 3. Below the cell size: Gauss-Newton on the bilinearly interpolated map, from the lattice maximum.
  const Pose2 lattice_pose{static_cast<double>(best.x) * res, static_cast<double>(best.y) * res,
                           normalize_angle(best.k * o.yaw_step_rad)};
  const SubcellRefinement refined = refine_subcell(sub_map, scan.points, lattice_pose, o.alpha, o.refiner);
  result.pose = refined.pose;
  result.refined = refined.converged;
  result.detail = scorer.score(best);
  result.index = best_index;
  Eigen::Matrix3d cov = refined.covariance;
  cov(0, 0) = std::max(cov(0, 0), o.min_sigma_xy_result_m * o.min_sigma_xy_result_m);
  cov(1, 1) = std::max(cov(1, 1), o.min_sigma_xy_result_m * o.min_sigma_xy_result_m);
  cov(2, 2) = std::max(cov(2, 2), o.min_sigma_yaw_result_rad * o.min_sigma_yaw_result_rad);
  result.covariance = cov;

  // Ambiguity: the best sample more than 3 cells (or 10 yaw steps) away from the winner.
  for (const auto& k : samples) {
    if (std::abs(k.x - best.x) > 3 || std::abs(k.y - best.y) > 3 || std::abs(k.k - best.k) > 10)
      result.second_best_index = std::max(result.second_best_index, scorer.score(k).index);
  }
  result.evaluations = scorer.evaluations();
  result.accepted = best_index >= o.acceptance_threshold;
  return result;
}

}  // namespace perennial::matching
