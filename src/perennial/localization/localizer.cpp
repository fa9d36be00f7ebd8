#include "perennial/localization/localizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "perennial/map/map_frame.hpp"
#include "perennial/map/sub_map.hpp"

namespace perennial::localization {

namespace {

matching::ScanMatcherOptions matcher_options(const LocalizerOptions& o) {
  matching::ScanMatcherOptions m = o.matcher;
  m.alpha = o.update == UpdateMode::kMasked ? o.alpha_masked : 0.0;  // alpha = 0: the unmasked case of eq. 1
  return m;
}

}  // namespace

Localizer::Localizer(map::TileCache& cache, const LocalizerOptions& options, const Pose2& initial_pose,
                     double initial_stamp)
    : cache_(cache),
      options_(options),
      matcher_(matcher_options(options)),
      filter_(options.filter),
      rng_(options.seed),
      last_match_stamp_(initial_stamp) {
  options_.validate();
  filter_.initialize(initial_pose, options_.initial_covariance);
}

void Localizer::predict(const filter::OdometryIncrement& inc) {
  if (inc.dt <= 0.0 && inc.ds == 0.0 && inc.dyaw == 0.0) return;
  filter_.predict(inc.ds, inc.dyaw, inc.dt);
  distance_since_match_ += std::abs(inc.ds);
  distance_since_update_ += std::abs(inc.ds);
}

OccupancyVector Localizer::thinned(const OccupancyVector& scan) {
  OccupancyVector out;
  out.stamp = scan.stamp;
  out.sensor_origin_car = scan.sensor_origin_car;
  out.pose_covariance = scan.pose_covariance;
  const double r2 = options_.max_point_range_m * options_.max_point_range_m;
  const bool has_from = scan.free_from.size() == scan.points.size();
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const Point2f& p = scan.points[i];
    const double dx = p.x - scan.sensor_origin_car.x, dy = p.y - scan.sensor_origin_car.y;
    if (dx * dx + dy * dy > r2) continue;
    out.points.push_back(p);
    if (has_from) out.free_from.push_back(scan.free_from[i]);
  }
  // Even thinning (every k-th point in firing order keeps the azimuth coverage of every laser).
  if (options_.max_points > 0 && out.points.size() > options_.max_points) {
    const double step = static_cast<double>(out.points.size()) / static_cast<double>(options_.max_points);
    std::vector<Point2f> kept;
    std::vector<float> kept_from;
    kept.reserve(options_.max_points);
    for (std::size_t i = 0; i < options_.max_points; ++i) {
      const auto k = static_cast<std::size_t>(static_cast<double>(i) * step);
      kept.push_back(out.points[k]);
      if (!out.free_from.empty()) kept_from.push_back(out.free_from[k]);
    }
    out.points = std::move(kept);
    out.free_from = std::move(kept_from);
  }
  return out;
}

ScanOutcome Localizer::process(const OccupancyVector& scan) {
  const double stamp = scan.stamp;
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
  ScanOutcome out;
  out.stamp = stamp;
  ++counters_.scans;
  const bool due = first_scan_ || distance_since_match_ >= options_.match_every_m ||
                   stamp - last_match_stamp_ >= options_.match_every_s;
  first_scan_ = false;
  OccupancyVector v;
  if (due) {
    const auto t0 = Clock::now();
    v = thinned(scan);
    times_.occupancy_vector += seconds(t0, Clock::now());
  }
  if (due && !v.points.empty()) {
    out.points = v.points.size();
    const Pose2 predicted = filter_.pose();
    const double radius = options_.max_point_range_m + options_.submap_margin_m;
    const auto t1 = Clock::now();
    cache_.require_disc({predicted.x, predicted.y}, radius);
    const map::SubMap sub = map::SubMap::assemble(cache_, {predicted.x, predicted.y}, radius);
    const auto t2 = Clock::now();
    const matching::ScanMatch m = matcher_.match(sub, v, predicted, filter_.pose_covariance(), rng_);
    times_.sub_map += seconds(t1, t2);
    times_.matching += seconds(t2, Clock::now());
    out.matched = true;
    out.index = m.index;
    ++counters_.matches;
    last_match_stamp_ = stamp;
    distance_since_match_ = 0.0;
    if (m.accepted) {
      filter::PoseUpdate u = filter_.update_pose(m.pose, m.covariance);
      if (!u.accepted && ++gated_run_ >= options_.gate_yield_after) {
        // The gate refused good-looking matches too often: trust the map over the filter this once,
        // with the covariance widened to what the innovation says.
        u = filter_.update_pose(m.pose, m.covariance + u.innovation_covariance);
        if (!u.accepted) {
          filter_.initialize(m.pose, m.covariance + filter_.pose_covariance());
          u.accepted = true;
        }
        ++counters_.gate_yields;
      }
      out.accepted = u.accepted;
      if (u.accepted) gated_run_ = 0;
      else ++counters_.rejected_gate;
    } else {
      ++counters_.rejected_threshold;
    }
    if (out.accepted) {
      ++counters_.accepted;
      rejection_run_ = 0;
    } else {
      counters_.longest_rejection_run = std::max(counters_.longest_rejection_run, ++rejection_run_);
    }
    // Map update (sections V-A, V-B): every update_every_m, at the estimated pose, only after a good match.
    if (options_.update != UpdateMode::kNone && out.accepted && distance_since_update_ >= options_.update_every_m) {
      map::MapUpdateOptions u = options_.map_update;
      u.respect_mask = options_.update == UpdateMode::kMasked;
      const auto t3 = Clock::now();
      const map::MapUpdateStats s = map::apply_map_frame(cache_, map::build_map_frame(cache_.grid(), v, filter_.pose()), u);
      times_.map_update += seconds(t3, Clock::now());
      counters_.cells_changed += s.changed_cells;
      ++counters_.map_updates;
      distance_since_update_ = 0.0;
      out.map_updated = true;
    }
  }
  out.estimate = filter_.pose();
  out.covariance = filter_.pose_covariance();
  cache_.end_scan();
  return out;
}

}  // namespace perennial::localization
