#include "perennial/matching/wide_search.hpp"

#include <algorithm>
#include <cmath>
#include <queue>

#include "perennial/core/error.hpp"
#include "perennial/matching/matching_index.hpp"

namespace perennial::matching {

void WideSearchOptions::validate() const {
  if (!(radius_m >= 0.0)) throw OptionsError("wide search: radius_m must be >= 0");
  if (!(yaw_half_range_rad >= 0.0)) throw OptionsError("wide search: yaw_half_range_rad must be >= 0");
  if (!(coarse_step_m > 0.0) || !(coarse_yaw_step_rad > 0.0))
    throw OptionsError("wide search: coarse steps must be > 0");
  if (max_points < 10 || candidates < 1 || coarse_keep < candidates)
    throw OptionsError("wide search: need max_points >= 10, candidates >= 1, coarse_keep >= candidates");
}

map::SubMap max_pooled(const map::SubMap& sub_map) {
  map::SubMap out = sub_map;
  const int w = sub_map.width(), h = sub_map.height();
  // Separable 3x3 max: rows then columns. The byte code orders occupancy in its low 7 bits; the fixed bit
  // is kept apart so a fixed neighbour marks the pooled cell fixed.
  std::vector<std::uint8_t> occ(static_cast<std::size_t>(w) * h), fix(occ.size());
  const auto& src = sub_map.cells();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t m = 0, f = 0;
      for (int dx = -1; dx <= 1; ++dx) {
        const int xx = std::clamp(x + dx, 0, w - 1);
        const std::uint8_t c = src[static_cast<std::size_t>(y) * w + xx];
        m = std::max<std::uint8_t>(m, c & 0x7F);
        f |= c & map::kFixedBit;
      }
      occ[static_cast<std::size_t>(y) * w + x] = m;
      fix[static_cast<std::size_t>(y) * w + x] = f;
    }
  auto& dst = out.mutable_cells();
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t m = 0, f = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        const int yy = std::clamp(y + dy, 0, h - 1);
        m = std::max(m, occ[static_cast<std::size_t>(yy) * w + x]);
        f |= fix[static_cast<std::size_t>(yy) * w + x];
      }
      dst[static_cast<std::size_t>(y) * w + x] = static_cast<std::uint8_t>(m | f);
    }
  return out;
}

namespace {

struct Coarse {
  double index;
  Pose2 pose;
  bool operator>(const Coarse& o) const { return index > o.index; }
};

bool distinct(const Pose2& a, const Pose2& b, const WideSearchOptions& o) {
  return std::hypot(a.x - b.x, a.y - b.y) > o.distinct_m ||
         std::abs(normalize_angle(a.yaw - b.yaw)) > o.distinct_yaw_rad;
}

}  // namespace

WideSearchResult wide_search(const map::SubMap& sub_map, const OccupancyVector& scan, Vec2 center,
                             double center_yaw, const WideSearchOptions& o, const ScanMatcher& matcher,
                             std::mt19937_64& rng) {
  o.validate();
  WideSearchResult result;
  if (scan.points.empty() || sub_map.width() == 0) return result;

  std::vector<Point2f> points;
  const double step =
      std::max(1.0, static_cast<double>(scan.points.size()) / static_cast<double>(o.max_points));
  for (double i = 0; i < static_cast<double>(scan.points.size()); i += step)
    points.push_back(scan.points[static_cast<std::size_t>(i)]);

  // Coarse pass: every heading of the range, every translation of the disc on a stride, pooled map.
  const map::SubMap pooled = max_pooled(sub_map);
  MatchingIndexEvaluator eval(pooled, matcher.options().alpha);
  const double res = sub_map.resolution();
  const auto stride = std::max<std::int64_t>(1, std::llround(o.coarse_step_m / res));
  const auto reach = static_cast<std::int64_t>(std::ceil(o.radius_m / res));
  const std::int64_t cx = std::llround(center.x / res), cy = std::llround(center.y / res);
  const int yaw_steps = static_cast<int>(std::floor(o.yaw_half_range_rad / o.coarse_yaw_step_rad));
  const int yaw_count = o.yaw_half_range_rad >= M_PI - 1e-9
                            ? static_cast<int>(std::lround(2 * M_PI / o.coarse_yaw_step_rad))
                            : 2 * yaw_steps + 1;
  std::priority_queue<Coarse, std::vector<Coarse>, std::greater<>> keep;  // min-heap of the best
  for (int k = 0; k < yaw_count; ++k) {
    const double yaw =
        normalize_angle(yaw_count == 2 * yaw_steps + 1 ? center_yaw + (k - yaw_steps) * o.coarse_yaw_step_rad
                                                       : center_yaw + k * o.coarse_yaw_step_rad);
    eval.set_rotation(points, yaw);
    for (std::int64_t dy = -reach; dy <= reach; dy += stride)
      for (std::int64_t dx = -reach; dx <= reach; dx += stride) {
        if (dx * dx + dy * dy > reach * reach) continue;
        const double v = eval.evaluate(cx + dx, cy + dy).index;
        ++result.coarse_evaluations;
        if (static_cast<int>(keep.size()) < o.coarse_keep) {
          keep.push({v, Pose2{static_cast<double>(cx + dx) * res, static_cast<double>(cy + dy) * res, yaw}});
        } else if (v > keep.top().index) {
          keep.pop();
          keep.push({v, Pose2{static_cast<double>(cx + dx) * res, static_cast<double>(cy + dy) * res, yaw}});
        }
      }
  }
  std::vector<Coarse> ranked;
  while (!keep.empty()) {
    ranked.push_back(keep.top());
    keep.pop();
  }
  std::reverse(ranked.begin(), ranked.end());  // best first
  std::vector<Pose2> seeds;
  for (const Coarse& c : ranked) {
    if (static_cast<int>(seeds.size()) >= o.candidates) break;
    if (std::all_of(seeds.begin(), seeds.end(), [&](const Pose2& s) { return distinct(s, c.pose, o); }))
      seeds.push_back(c.pose);
  }

  // Fine pass: the normal matcher around each seed, within the coarse lattice's spacing.
  const double sxy = o.coarse_step_m, syaw = o.coarse_yaw_step_rad;
  const Eigen::Matrix3d seed_cov = Eigen::Vector3d(sxy * sxy / 9.0, sxy * sxy / 9.0, syaw * syaw / 9.0)
                                       .asDiagonal();  // spread_scale 3 -> one step
  std::vector<MatchResult> refined;
  for (const Pose2& s : seeds) refined.push_back(matcher.match(sub_map, scan, s, seed_cov, rng));
  if (refined.empty()) return result;
  const auto best =
      std::max_element(refined.begin(), refined.end(),
                       [](const MatchResult& a, const MatchResult& b) { return a.score < b.score; });
  result.best = *best;
  result.found = true;
  for (const MatchResult& m : refined)
    if (distinct(m.pose, best->pose, o) && m.score > result.runner_up_index) {
      result.runner_up_index = m.score;
      result.runner_up = m.pose;
    }
  return result;
}

}  // namespace perennial::matching
