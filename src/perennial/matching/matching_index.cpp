#include "perennial/matching/matching_index.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace perennial::matching {
namespace {

/// floor(v) as an integer, exactly as static_cast<std::int64_t>(std::floor(v)) for |v| < 2^63, without the
/// libm call (the build targets generic x86-64, where floor is not an instruction): two per point.
inline std::int64_t floor_to_int(double v) {
  const auto t = static_cast<std::int64_t>(v);  // truncation toward zero
  return t - (static_cast<double>(t) > v ? 1 : 0);
}

/// Eq. 1 from the integer sums: sum_a, sum_b of f*2500 and the counts.
double index_from_sums(double sum_a, double sum_b, double n_a, double n_b, double alpha) {
  const double den = n_a + alpha * n_b;
  if (den <= 0.0) return 0.5;
  return 0.5 + (sum_a + alpha * sum_b) / (2.0 * 2500.0 * den);
}

}  // namespace

MatchingIndexResult matching_index_reference(const map::SubMap& map, std::span<const Point2f> points_car,
                                             const Pose2& T_map_car, double alpha) {
  const bool masked = alpha > 0.0;
  double sum_a = 0.0, sum_b = 0.0;
  MatchingIndexResult r;
  for (const Point2f& p : points_car) {
    const Vec2 w = T_map_car.apply({p.x, p.y});
    const auto ix = static_cast<std::int64_t>(std::floor(w.x * map.inverse_resolution())) - map.origin().x;
    const auto iy = static_cast<std::int64_t>(std::floor(w.y * map.inverse_resolution())) - map.origin().y;
    if (!map.contains(ix, iy)) {
      ++r.n_outside;
      ++r.n_a;  // unknown: f = 0
      continue;
    }
    const int term = scaled_match_term(map.occupancy(ix, iy));
    if (masked && map.fixed(ix, iy)) {
      sum_b += term;
      ++r.n_b;
    } else {
      sum_a += term;
      ++r.n_a;
    }
  }
  r.index = index_from_sums(sum_a, sum_b, r.n_a, r.n_b, masked ? alpha : 0.0);
  return r;
}

MatchingIndexEvaluator::MatchingIndexEvaluator(const map::SubMap& map, double alpha)
    : map_(map), alpha_(alpha) {
  for (int code = 0; code < 256; ++code) {
    const int occ = std::min(code & 0x7F, 100);
    const bool fixed = (code & map::kFixedBit) != 0 && alpha > 0.0;
    term_[code] = scaled_match_term(occ);
    fixed_term_[code] =
        fixed ? (static_cast<std::uint64_t>(term_[code] + 2500) | (std::uint64_t{1} << 32)) : 0;
  }
}

void MatchingIndexEvaluator::set_rotation(std::span<const Point2f> points_car, double yaw) {
  yaw_ = yaw;
  const double c = std::cos(yaw), s = std::sin(yaw), inv = map_.inverse_resolution();
  const std::size_t n = points_car.size();
  cell_dx_.resize(n);
  cell_dy_.resize(n);
  linear_.resize(n);
  min_dx_ = min_dy_ = std::numeric_limits<std::int64_t>::max();
  max_dx_ = max_dy_ = std::numeric_limits<std::int64_t>::min();
  const auto stride = static_cast<std::int64_t>(map_.stride());
  for (std::size_t i = 0; i < n; ++i) {
    const double x = points_car[i].x, y = points_car[i].y;
    const std::int64_t dx = floor_to_int((c * x - s * y) * inv);
    const std::int64_t dy = floor_to_int((s * x + c * y) * inv);
    cell_dx_[i] = static_cast<std::int32_t>(dx);
    cell_dy_[i] = static_cast<std::int32_t>(dy);
    linear_[i] = dy * stride + dx;
    min_dx_ = std::min(min_dx_, dx);
    max_dx_ = std::max(max_dx_, dx);
    min_dy_ = std::min(min_dy_, dy);
    max_dy_ = std::max(max_dy_, dy);
  }
}

MatchingIndexResult MatchingIndexEvaluator::finish(std::int64_t sum_all, std::uint64_t fixed_packed,
                                                   int n) const {
  MatchingIndexResult r;
  if (alpha_ > 0.0) {
    const auto n_b = static_cast<std::int64_t>(fixed_packed >> 32);
    const std::int64_t sum_b = static_cast<std::int64_t>(fixed_packed & 0xFFFFFFFFu) - 2500 * n_b;
    r.n_b = static_cast<int>(n_b);
    r.n_a = n - r.n_b;
    r.index = index_from_sums(static_cast<double>(sum_all - sum_b), static_cast<double>(sum_b), r.n_a, r.n_b,
                              alpha_);
  } else {
    r.n_a = n;
    r.index = index_from_sums(static_cast<double>(sum_all), 0.0, n, 0.0, 0.0);
  }
  return r;
}

MatchingIndexResult MatchingIndexEvaluator::evaluate_checked(std::int64_t dx, std::int64_t dy) const {
  std::int64_t sum_all = 0;
  std::uint64_t packed = 0;
  int outside = 0;
  const std::size_t n = cell_dx_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t ix = dx + cell_dx_[i], iy = dy + cell_dy_[i];
    if (!map_.contains(ix, iy)) {
      ++outside;  // unknown: contributes f = 0 to class a
      continue;
    }
    const std::uint8_t code = map_.code(ix, iy);
    sum_all += term_[code];
    packed += fixed_term_[code];
  }
  MatchingIndexResult r = finish(sum_all, packed, static_cast<int>(n));
  r.n_outside = outside;
  return r;
}

MatchingIndexResult MatchingIndexEvaluator::evaluate(std::int64_t cell_x, std::int64_t cell_y) const {
  const std::int64_t dx = cell_x - map_.origin().x, dy = cell_y - map_.origin().y;
  const std::size_t n = linear_.size();
  if (n == 0) return {};
  if (dx + min_dx_ < 0 || dy + min_dy_ < 0 || dx + max_dx_ >= map_.width() || dy + max_dy_ >= map_.height())
    return evaluate_checked(dx, dy);
  // Hot loop: every point is inside; one byte load and table lookups per point, four independent sums.
  const std::uint8_t* base = map_.cells().data() + dy * static_cast<std::int64_t>(map_.stride()) + dx;
  const std::int64_t* off = linear_.data();
  std::int64_t s0 = 0, s1 = 0, s2 = 0, s3 = 0;
  std::size_t i = 0;
  if (alpha_ > 0.0) {
    std::uint64_t p0 = 0, p1 = 0;
    for (; i + 2 <= n; i += 2) {
      const std::uint8_t c0 = base[off[i]], c1 = base[off[i + 1]];
      s0 += term_[c0];
      s1 += term_[c1];
      p0 += fixed_term_[c0];
      p1 += fixed_term_[c1];
    }
    for (; i < n; ++i) {
      const std::uint8_t c0 = base[off[i]];
      s0 += term_[c0];
      p0 += fixed_term_[c0];
    }
    return finish(s0 + s1, p0 + p1, static_cast<int>(n));
  }
  for (; i + 4 <= n; i += 4) {
    s0 += term_[base[off[i]]];
    s1 += term_[base[off[i + 1]]];
    s2 += term_[base[off[i + 2]]];
    s3 += term_[base[off[i + 3]]];
  }
  for (; i < n; ++i) s0 += term_[base[off[i]]];
  return finish(s0 + s1 + s2 + s3, 0, static_cast<int>(n));
}

}  // namespace perennial::matching
