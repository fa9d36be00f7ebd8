#include "perennial/matching/scan_to_scan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "perennial/core/error.hpp"
#include "perennial/map/tile.hpp"
#include "perennial/matching/subcell_refiner.hpp"

namespace perennial::matching {
using map::CellIndex;
using map::TileKey;

void ScanToScanOptions::validate() const {
  if (!(resolution_m > 0.0)) throw OptionsError("scan-to-scan: resolution_m must be > 0");
  if (!(blur_sigma_cells > 0.0)) throw OptionsError("scan-to-scan: blur_sigma_cells must be > 0");
  if (!(max_range_m > 0.0)) throw OptionsError("scan-to-scan: max_range_m must be > 0");
  if (max_points < 3) throw OptionsError("scan-to-scan: max_points must be >= 3");
  if (!(acceptance_threshold >= 0.0 && acceptance_threshold <= 1.0))
    throw OptionsError("scan-to-scan: acceptance_threshold must be in [0, 1]");
  if (!(icp_prior_sigma_xy_m > 0.0) || !(icp_prior_sigma_xy_per_m >= 0.0) ||
      !(icp_prior_sigma_yaw_rad > 0.0) || !(icp_prior_sigma_yaw_per_rad >= 0.0))
    throw OptionsError(
        "scan-to-scan: the icp_prior sigmas must be > 0 (their per-metre and per-radian terms >= 0)");
  matcher.validate();
}

namespace {

map::TileGrid frame_grid(double resolution) { return map::TileGrid({resolution * 1000.0, resolution}); }

}  // namespace

namespace {

// What build() and thin_points() work in, per thread, made once and reused: the likelihood field's
// distances alone are 4 bytes a cell (10 MB for a 40 m frame at 5 cm). Made and freed at every scan,
// such buffers left holes in the heap that the long-lived blocks allocated between them (a frame's scan,
// a tile) cut up, so the next one was placed above them: build-map's heap grew with the drive
// (docs/map-generations.md, "Memory of a drive").
struct Scratch {
  std::vector<Vec2> samples;
  std::vector<float> distance2;
  std::vector<Point2f> thinned;
  std::vector<std::uint64_t> seen;  ///< thin_points' cells: open addressing, kEmptyCell = free
  BucketIndex near;                 ///< the thinned points by bucket, for their normals
};
thread_local Scratch scratch;

// seen[] holds key + 1, 0 marking a free slot; the one key whose key + 1 is 0 (the cell (-1, -1)) is
// tracked by a flag instead.
constexpr std::uint64_t kEmptyCell = 0;

void thin_points_into(const std::vector<Point2f>& points, double resolution, double max_range,
                      std::size_t max_points, std::vector<Point2f>& out) {
  out.clear();
  std::vector<std::uint64_t>& seen = scratch.seen;
  const std::size_t slots = std::bit_ceil(std::max<std::size_t>(2 * points.size(), 16));
  seen.assign(slots, kEmptyCell);
  const std::uint64_t mask = slots - 1;
  bool seen_wrapped = false;  // the cell whose key + 1 is 0
  const double inv = 1.0 / resolution, r2 = max_range * max_range;
  for (const Point2f& p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
    if (static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y > r2) continue;
    const auto cx = static_cast<std::int64_t>(std::floor(p.x * inv)),
               cy = static_cast<std::int64_t>(std::floor(p.y * inv));
    const std::uint64_t key =
        (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) | static_cast<std::uint32_t>(cy);
    const std::uint64_t stored = key + 1;
    bool fresh = false;
    if (stored == kEmptyCell) {
      fresh = !seen_wrapped;
      seen_wrapped = true;
    } else {
      std::uint64_t s = bucket_hash(key) & mask;
      while (seen[s] != kEmptyCell && seen[s] != stored) s = (s + 1) & mask;
      fresh = seen[s] == kEmptyCell;
      seen[s] = stored;
    }
    if (fresh) out.push_back(p);
  }
  if (out.size() > max_points) {  // evenly spaced subset, deterministic (in place: i * stride >= i)
    const double stride = static_cast<double>(out.size()) / static_cast<double>(max_points);
    for (std::size_t i = 0; i < max_points; ++i)
      out[i] = out[static_cast<std::size_t>(static_cast<double>(i) * stride)];
    out.resize(max_points);
  }
}

}  // namespace

std::vector<Point2f> thin_points(const std::vector<Point2f>& points, double resolution, double max_range,
                                 std::size_t max_points) {
  std::vector<Point2f> out;
  thin_points_into(points, resolution, max_range, max_points, out);
  return out;
}

ReferenceFrame ReferenceFrame::build(const OccupancyVector& scan, const ScanToScanOptions& o) {
  ReferenceFrame f;
  f.rebuild(scan, o);
  return f;
}

void ReferenceFrame::rebuild(const OccupancyVector& scan, const ScanToScanOptions& o) {
  surfels_.clear();
  buckets_.clear();
  bucket_m_ = 0.5;
  const map::TileGrid grid = frame_grid(o.resolution_m);
  const double r2 = o.max_range_m * o.max_range_m;
  std::vector<Vec2>& pts = scratch.samples;  // the surface samples: the points and, between close
  pts.clear();                               // neighbours, the segment
  pts.reserve(scan.points.size() * 2);
  const auto usable = [r2](const Point2f& p) {
    return std::isfinite(p.x) && std::isfinite(p.y) &&
           static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y <= r2;
  };
  for (const Point2f& p : scan.points)
    if (usable(p)) pts.push_back({p.x, p.y});
  // Sparse scans (a 2D laser's 1 deg beams are 17 cm apart at 10 m): the surface between two consecutive
  // close endpoints is drawn too, so the next scan's points, which fall between them, meet a surface.
  if (o.connect_neighbours_m > 0.0) {
    const double step = 0.5 * o.resolution_m;
    for (std::size_t i = 1; i < scan.points.size(); ++i) {
      const Point2f& a = scan.points[i - 1];
      const Point2f& b = scan.points[i];
      if (!usable(a) || !usable(b)) continue;
      const double dx = b.x - a.x, dy = b.y - a.y, d = std::hypot(dx, dy);
      if (d > o.connect_neighbours_m || d < 2.0 * step) continue;
      const int n = static_cast<int>(d / step);
      for (int k = 1; k < n; ++k) {
        const double u = static_cast<double>(k) / n;
        pts.push_back({a.x + u * dx, a.y + u * dy});
      }
    }
  }
  if (pts.empty()) {
    grid_.reset(grid, {}, 0, 0);  // empty (its storage kept)
    return;
  }
  double min_x = 0.0, max_x = 0.0, min_y = 0.0, max_y = 0.0;
  for (const Vec2& p : pts) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  // The frame's grid is oriented with the car and holds every point (plus the fall-off margin).
  const int k = static_cast<int>(std::ceil(3.0 * o.blur_sigma_cells));
  const int margin = k + 2;
  const CellIndex lo = grid.cell_of({min_x, min_y}), hi = grid.cell_of({max_x, max_y});
  const CellIndex origin{lo.x - margin, lo.y - margin};
  const int w = static_cast<int>(hi.x - lo.x + 1 + 2 * margin),
            h = static_cast<int>(hi.y - lo.y + 1 + 2 * margin);
  // Every sample is within max_range of the car, so no frame is wider than `side`: the grid's storage
  // (and the distances') is made that size at once when a scan fills at least a quarter of it, as the
  // car's scans do, so later scans never grow it (each growth left its old block a hole in the heap).
  const auto need = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  const auto side =
      static_cast<std::size_t>(2.0 * std::ceil(o.max_range_m / o.resolution_m) + 2 + 2 * margin);
  const std::size_t room = side * side <= 4 * need ? side * side : need;
  grid_.reserve(room);
  grid_.reset(grid, origin, w, h);
  // A likelihood field, exact to the point (not to its cell: quantising each wall to a row of cells would
  // bias every match by up to half a cell): 50 + 50 exp(-d^2 / 2 sigma^2), d from the cell centre to the
  // nearest surface sample, max over samples.
  std::vector<float>& best = scratch.distance2;
  best.reserve(room);
  best.assign(static_cast<std::size_t>(w) * h, std::numeric_limits<float>::infinity());
  const double inv = grid.inverse_resolution();
  for (const Vec2& p : pts) {
    const double u = p.x * inv - static_cast<double>(origin.x), v = p.y * inv - static_cast<double>(origin.y);
    const auto cx = static_cast<std::int64_t>(std::floor(u)), cy = static_cast<std::int64_t>(std::floor(v));
    for (std::int64_t y = cy - k; y <= cy + k; ++y) {
      const double dy = (static_cast<double>(y) + 0.5) - v;
      float* row = &best[static_cast<std::size_t>(y) * static_cast<std::size_t>(w)];
      for (std::int64_t x = cx - k; x <= cx + k; ++x) {
        const double dx = (static_cast<double>(x) + 0.5) - u;
        row[x] = std::min(row[x], static_cast<float>(dx * dx + dy * dy));
      }
    }
  }
  std::vector<std::uint8_t>& c = grid_.mutable_cells();
  const double inv2s2 = 0.5 / (o.blur_sigma_cells * o.blur_sigma_cells);
  const double cut = static_cast<double>(k) * k;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (best[i] <= cut)
      c[i] = static_cast<std::uint8_t>(std::lround(map::kUnknownValue + 50.0 * std::exp(-best[i] * inv2s2)));
  // Surfels for the point-to-line refinement: each point (thinned to one per cell) with the normal of the
  // line through its neighbours.
  std::vector<Point2f>& thinned = scratch.thinned;
  thin_points_into(scan.points, o.resolution_m, o.max_range_m, 1u << 30, thinned);
  bucket_m_ = o.icp_normal_radius_m;
  BucketIndex& raw = scratch.near;
  raw.clear();
  const double ib = 1.0 / bucket_m_;
  for (std::size_t i = 0; i < thinned.size(); ++i)
    raw.add(bucket_key(static_cast<std::int64_t>(std::floor(thinned[i].x * ib)),
                       static_cast<std::int64_t>(std::floor(thinned[i].y * ib))),
            static_cast<std::uint32_t>(i));
  raw.finish();
  const double rr = o.icp_normal_radius_m * o.icp_normal_radius_m;
  for (std::size_t i = 0; i < thinned.size(); ++i) {
    const Vec2 p{thinned[i].x, thinned[i].y};
    const auto bx = static_cast<std::int64_t>(std::floor(p.x * ib)),
               by = static_cast<std::int64_t>(std::floor(p.y * ib));
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    int n = 0;
    for (std::int64_t y = by - 1; y <= by + 1; ++y)
      for (std::int64_t x = bx - 1; x <= bx + 1; ++x) {
        for (const std::uint32_t j : raw.find(bucket_key(x, y))) {
          const double dx = thinned[j].x - p.x, dy = thinned[j].y - p.y;
          if (dx * dx + dy * dy > rr) continue;
          sx += dx, sy += dy, sxx += dx * dx, sxy += dx * dy, syy += dy * dy;
          ++n;
        }
      }
    if (n < 3) continue;
    const double mx = sx / n, my = sy / n;
    const double cxx = sxx / n - mx * mx, cxy = sxy / n - mx * my, cyy = syy / n - my * my;
    // Smallest eigenvector of the 2x2 covariance = the normal; require a line (not a blob).
    const double tr = cxx + cyy, det = cxx * cyy - cxy * cxy;
    const double disc = std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
    const double l_small = 0.5 * tr - disc, l_big = 0.5 * tr + disc;
    if (!(l_big > 0.0) || l_small > 0.1 * l_big) continue;
    const double ang = 0.5 * std::atan2(2.0 * cxy, cxx - cyy);  // direction of the big axis
    const Surfel sf{{p.x + mx, p.y + my}, {-std::sin(ang), std::cos(ang)}};
    buckets_.add(bucket_key(static_cast<std::int64_t>(std::floor(sf.p.x * ib)),
                            static_cast<std::int64_t>(std::floor(sf.p.y * ib))),
                 static_cast<std::uint32_t>(surfels_.size()));
    surfels_.push_back(sf);
  }
  buckets_.finish();
}

ReferenceFrame::Refinement ReferenceFrame::refine(const std::vector<Point2f>& points, const Pose2& start,
                                                  const ScanToScanOptions& o, const Pose2& prior,
                                                  const Eigen::Matrix3d& prior_information) const {
  Refinement r;
  r.pose = start;
  if (surfels_.empty()) return r;
  const double ib = 1.0 / bucket_m_, dmax2 = o.icp_max_distance_m * o.icp_max_distance_m;
  const int reach = static_cast<int>(std::ceil(o.icp_max_distance_m * ib));
  Pose2 pose = start;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sse = 0.0;
  for (int it = 0; it < o.icp_iterations; ++it) {
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    sse = 0.0;
    std::size_t pairs = 0;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    for (const Point2f& p : points) {
      const double qx = pose.x + c * p.x - s * p.y, qy = pose.y + s * p.x + c * p.y;
      const auto bx = static_cast<std::int64_t>(std::floor(qx * ib)),
                 by = static_cast<std::int64_t>(std::floor(qy * ib));
      const Surfel* best = nullptr;
      double best_d2 = dmax2;
      for (std::int64_t y = by - reach; y <= by + reach; ++y)
        for (std::int64_t x = bx - reach; x <= bx + reach; ++x) {
          for (const std::uint32_t j : buckets_.find(bucket_key(x, y))) {
            const Surfel& sf = surfels_[j];
            const double d2 = (sf.p.x - qx) * (sf.p.x - qx) + (sf.p.y - qy) * (sf.p.y - qy);
            if (d2 < best_d2) {
              best_d2 = d2;
              best = &sf;
            }
          }
        }
      if (best == nullptr) continue;
      // residual = n . (q - p_ref); d q / d yaw = (-s px - c py, c px - s py)
      const double e = best->n.x * (qx - best->p.x) + best->n.y * (qy - best->p.y);
      const Eigen::Vector3d J(best->n.x, best->n.y,
                              best->n.x * (-s * p.x - c * p.y) + best->n.y * (c * p.x - s * p.y));
      // Huber weight (1 cm): a few wrong pairs (new structure, moving objects) do not pull.
      const double w = std::abs(e) < 0.01 ? 1.0 : 0.01 / std::abs(e);
      H += w * J * J.transpose();
      g += w * J * e;
      sse += e * e;
      ++pairs;
    }
    r.pairs = pairs;
    {  // the odometry prior
      const Eigen::Vector3d e(pose.x - prior.x, pose.y - prior.y, normalize_angle(pose.yaw - prior.yaw));
      // The point-to-line terms are in m^2 with unit weights: the prior is scaled by the residual variance
      // (1 cm^2) so both speak in the same units.
      H += 1e-4 * prior_information;
      g += 1e-4 * prior_information * e;
    }
    if (pairs < 10 || std::abs(H.determinant()) < 1e-12) return r;
    const Eigen::Vector3d d = -H.ldlt().solve(g);
    pose = Pose2{pose.x + d(0), pose.y + d(1), normalize_angle(pose.yaw + d(2))};
    r.rms_m = std::sqrt(sse / static_cast<double>(pairs));
    if (std::hypot(d(0), d(1)) < 1e-5 && std::abs(d(2)) < 1e-6) break;
  }
  if (std::hypot(pose.x - start.x, pose.y - start.y) > 2.0 * o.icp_max_distance_m) return r;
  r.pose = pose;
  r.ok = true;
  // Covariance: residual variance over the information, the points counted as 60 independent ones.
  const double sigma2 = std::max(r.rms_m * r.rms_m, 1e-6);
  r.covariance = H.inverse() * sigma2 * (static_cast<double>(r.pairs) / 60.0);
  return r;
}

ScanToScanMatcher::ScanToScanMatcher(ScanToScanOptions options)
    : options_(std::move(options)), matcher_(options_.matcher) {
  options_.validate();
}

MatchResult ScanToScanMatcher::match(const ReferenceFrame& previous, const OccupancyVector& current,
                                     const Pose2& predicted, const Eigen::Matrix3d& predicted_covariance,
                                     std::mt19937_64& rng) const {
  MatchResult r;
  r.pose = predicted;
  r.score = 0.5;  // eq. 1's "no information" until matched
  r.covariance = predicted_covariance;
  if (previous.empty()) return r;
  OccupancyVector thinned;
  thinned.stamp = current.stamp;
  thinned.points =
      thin_points(current.points, options_.resolution_m, options_.max_range_m, options_.max_points);
  r.points = thinned.points.size();
  if (thinned.points.size() < 3) return r;
  const MatchResult m = matcher_.match(previous.grid(), thinned, predicted, predicted_covariance, rng);
  r.score = m.score;
  r.evaluations = m.evaluations;
  r.iterations = m.iterations;
  // Not m.refined: the refiner's convergence test (1e-3 cell) often ends in a sub-millimetre oscillation
  // between bilinear patches; when it leaves its basin it returns the lattice pose, also usable.
  r.accepted = m.score >= options_.acceptance_threshold;
  if (r.accepted) {
    const double dist = std::hypot(predicted.x, predicted.y), turn = std::abs(predicted.yaw);
    const double sxy = options_.icp_prior_sigma_xy_m + options_.icp_prior_sigma_xy_per_m * dist;
    const double syaw = options_.icp_prior_sigma_yaw_rad + options_.icp_prior_sigma_yaw_per_rad * turn;
    const Eigen::Matrix3d info =
        Eigen::Vector3d(1.0 / (sxy * sxy), 1.0 / (sxy * sxy), 1.0 / (syaw * syaw)).asDiagonal();
    const ReferenceFrame::Refinement icp = previous.refine(thinned.points, m.pose, options_, predicted, info);
    if (icp.ok) {
      r.pose = icp.pose;
      r.covariance = icp.covariance;
      r.refined = true;
      return r;
    }
  }
  if (r.accepted) {
    r.pose = m.pose;
    r.covariance = m.covariance;
  }
  return r;
}

}  // namespace perennial::matching
