#include "perennial/localization/carmen_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <istream>
#include <limits>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "perennial/core/error.hpp"
#include "perennial/map/sub_map.hpp"
#include "perennial/map/tile_cache.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::localization {
namespace {

/// Indices of a longest strictly increasing subsequence of `v` (patience sorting, O(n log n)).
std::vector<std::size_t> longest_increasing_run(const std::vector<double>& v) {
  std::vector<std::size_t> tails;  // tails[k]: index of the smallest last value of an increasing run of k+1
  std::vector<std::size_t> parent(v.size(), v.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const auto it =
        std::lower_bound(tails.begin(), tails.end(), v[i], [&](std::size_t j, double x) { return v[j] < x; });
    if (it != tails.begin()) parent[i] = *(it - 1);
    if (it == tails.end())
      tails.push_back(i);
    else
      *it = i;
  }
  std::vector<std::size_t> out;
  if (tails.empty()) return out;
  for (std::size_t i = tails.back(); i < v.size(); i = parent[i]) out.push_back(i);
  std::reverse(out.begin(), out.end());
  return out;
}

/// The drive clock: stamps on the longest increasing run kept, the others interpolated (by position in
/// the file) between their kept neighbours, or 1 ms apart before the first / after the last kept one.
std::vector<double> drive_clock(const std::vector<double>& stamps, std::size_t& retimed) {
  const std::vector<std::size_t> kept = longest_increasing_run(stamps);
  std::vector<double> t(stamps.size());
  retimed = stamps.size() - kept.size();
  constexpr double kEdgeStep = 1e-3;
  for (std::size_t j = 0; j < kept.front(); ++j)
    t[j] = stamps[kept.front()] - static_cast<double>(kept.front() - j) * kEdgeStep;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    const std::size_t a = kept[k];
    t[a] = stamps[a];
    if (k + 1 == kept.size()) {
      for (std::size_t j = a + 1; j < stamps.size(); ++j)
        t[j] = stamps[a] + static_cast<double>(j - a) * kEdgeStep;
    } else {
      const std::size_t b = kept[k + 1];
      for (std::size_t j = a + 1; j < b; ++j)
        t[j] = stamps[a] + (stamps[b] - stamps[a]) * static_cast<double>(j - a) / static_cast<double>(b - a);
    }
  }
  return t;
}

/// The odometry increment from pose a to pose b as the filter's (ds, dyaw): the heading change, and the
/// distance along the mid-step heading (the filter's midpoint model), signed by the direction of travel.
/// A differential-drive robot has no side slip, so the relative motion is an arc and this is exact.
filter::OdometryStep step_between(const Pose2& a, const Pose2& b, double t0, double t1) {
  const Pose2 d = a.inverse().compose(b);
  filter::OdometryStep s;
  s.stamp0 = t0;
  s.stamp1 = t1;
  s.dyaw = d.yaw;
  const double along = d.x * std::cos(0.5 * d.yaw) + d.y * std::sin(0.5 * d.yaw);
  s.ds = std::copysign(std::hypot(d.x, d.y), along);
  return s;
}

std::string drive_name(const std::filesystem::path& source) {
  std::filesystem::path p = source.filename();
  while (p.has_extension()) p = p.stem();
  return p.string();
}

/// The mean tv of the messages stamped in [t0, t1] (sorted by stamp), else of the one nearest to the
/// middle of the interval.
double mean_tv(const std::vector<CarmenVelocity>& v, double t0, double t1) {
  const auto by_stamp = [](const CarmenVelocity& a, double t) { return a.stamp < t; };
  auto lo = std::lower_bound(v.begin(), v.end(), std::min(t0, t1), by_stamp);
  double sum = 0.0;
  int n = 0;
  for (auto it = lo; it != v.end() && it->stamp <= std::max(t0, t1); ++it, ++n) sum += it->tv;
  if (n > 0) return sum / n;
  const double mid = 0.5 * (t0 + t1);
  auto it = std::lower_bound(v.begin(), v.end(), mid, by_stamp);
  if (it == v.end()) return v.back().tv;
  if (it != v.begin() && mid - (it - 1)->stamp < it->stamp - mid) --it;
  return it->tv;
}

}  // namespace

std::vector<CarmenVelocity> read_carmen_velocities(std::istream& in, std::string_view source) {
  std::vector<CarmenVelocity> out;
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.rfind("ODOM ", 0) != 0) continue;
    std::istringstream fields(line.substr(5));
    double x = 0, y = 0, theta = 0, accel = 0;
    CarmenVelocity v;
    if (!(fields >> x >> y >> theta >> v.tv >> v.rv >> accel >> v.stamp) || !std::isfinite(v.tv) ||
        !std::isfinite(v.stamp))
      throw InputError(fmt::format("{}:{}: ODOM line is not `ODOM x y theta tv rv accel ipc_timestamp ...`",
                                   source, number));
    out.push_back(v);
  }
  return out;
}

CarmenInputs carmen_inputs_from_log(const mapping::CarmenLog& log, const std::filesystem::path& source,
                                    const LocalizerOptions& options,
                                    const std::vector<CarmenVelocity>& velocities) {
  options.validate();
  if (log.scans.size() < 2)
    throw InputError(
        fmt::format("{}: {} laser scan(s): a drive needs at least two", source.string(), log.scans.size()));
  CarmenInputs out;
  out.report = log.report;
  DayInputs& in = out.day;
  in.directory = source;
  in.name = drive_name(source);
  in.truth_source = "none";

  // The odometry of every scan: the pose its laser message carries (the logger's odometry at the scan
  // itself), or, in a log whose laser messages carry none, the ODOM messages interpolated at its stamp.
  const bool laser_poses = std::any_of(log.scans.begin(), log.scans.end(), [](const mapping::CarmenScan& s) {
    return s.odometry.x != 0.0 || s.odometry.y != 0.0 || s.odometry.yaw != 0.0;
  });
  std::vector<Pose2> odometry(log.scans.size());
  if (laser_poses) {
    for (std::size_t i = 0; i < log.scans.size(); ++i) odometry[i] = log.scans[i].odometry;
  } else {
    if (log.odometry.size() < 2)
      throw InputError(
          fmt::format("{}: no odometry: the laser messages carry no pose and there are {} ODOM "
                      "messages",
                      source.string(), log.odometry.size()));
    std::vector<filter::TimedPose> rows;
    rows.reserve(log.odometry.size());
    for (const mapping::CarmenOdometry& o : log.odometry) rows.push_back({o.stamp, o.pose});
    const filter::Trajectory odom = filter::build_trajectory(rows).trajectory;
    for (std::size_t i = 0; i < log.scans.size(); ++i)
      odometry[i] = *odom.at(log.scans[i].stamp, filter::Extrapolation::kClamp);
    out.odometry_from_odom_messages = true;
  }

  out.log_stamps.reserve(log.scans.size());
  for (const mapping::CarmenScan& s : log.scans) out.log_stamps.push_back(s.stamp);
  const std::vector<double> clock = drive_clock(out.log_stamps, out.stamps_retimed);
  // The reverse fix (header): only when the log reports velocities at all.
  std::vector<CarmenVelocity> tv(velocities);
  std::stable_sort(tv.begin(), tv.end(),
                   [](const CarmenVelocity& a, const CarmenVelocity& b) { return a.stamp < b.stamp; });
  const bool has_tv = std::any_of(tv.begin(), tv.end(), [](const CarmenVelocity& v) { return v.tv != 0.0; });
  constexpr double kMinSpeed = 0.01;  // [m/s] below this the direction is not trusted
  in.scans.reserve(log.scans.size());
  in.odometry.reserve(log.scans.size() - 1);
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    OccupancyVector v = log.scans[i].scan;
    v.stamp = clock[i];
    in.scans.push_back(std::move(v));
    if (i == 0) continue;
    filter::OdometryStep step = step_between(odometry[i - 1], odometry[i], clock[i - 1], clock[i]);
    if (has_tv) {
      const double speed = mean_tv(tv, out.log_stamps[i - 1], out.log_stamps[i]);
      const double signed_ds = speed < -kMinSpeed  ? -std::abs(step.ds)
                               : speed > kMinSpeed ? std::abs(step.ds)
                                                   : step.ds;
      if (signed_ds != step.ds && step.ds != 0.0) ++out.steps_reversed;
      step.ds = signed_ds;
    }
    in.odometry.push_back(step);
  }
  if (out.stamps_retimed > 0)
    in.warnings.push_back(fmt::format(
        "{} scans stamped out of order: the drive follows the file order, on a clock interpolated for them; "
        "trajectory.tum has every scan at its own stamp, sorted",
        out.stamps_retimed));
  if (out.steps_reversed > 0)
    in.warnings.push_back(fmt::format(
        "{} odometry steps moved forward while the ODOM velocity was negative: driven backwards instead",
        out.steps_reversed));
  if (out.odometry_from_odom_messages)
    in.warnings.push_back(
        "the laser messages carry no odometry pose: ODOM messages interpolated at the scans");
  return out;
}

CarmenInputs load_carmen_inputs(const std::filesystem::path& log_file, const LocalizerOptions& options,
                                const mapping::CarmenReadOptions& read) {
  const auto t0 = std::chrono::steady_clock::now();
  // The text once: the log reader and the ODOM velocities (which the reader does not keep) read it.
  const std::string text = mapping::read_text_maybe_compressed(log_file);
  std::istringstream log_text(text), velocity_text(text);
  const mapping::CarmenLog log =
      mapping::read_carmen_log(log_text, log_file.string(), read, /*require_odometry=*/true);
  CarmenInputs in = carmen_inputs_from_log(log, log_file, options,
                                           read_carmen_velocities(velocity_text, log_file.string()));
  in.day.read_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return in;
}

double drive_time_of(const CarmenInputs& inputs, double log_stamp) {
  const std::vector<double>& s = inputs.log_stamps;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (std::abs(s[i] - log_stamp) <= 1e-3) return inputs.day.scans[i].stamp;
  // No scan at that stamp: the first scan (in drive order) stamped after it.
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s[i] > log_stamp) return inputs.day.scans[i].stamp;
  throw InputError(fmt::format("{}: no scan at or after t={:.6f} (the log ends at {:.6f})",
                               inputs.day.directory.string(), log_stamp,
                               *std::max_element(s.begin(), s.end())));
}

void restore_log_stamps(const CarmenInputs& inputs, DriveResult& result) {
  const std::vector<double>& scans = inputs.day.scans.stamps();
  for (ScanRecord& r : result.records) {
    const auto it = std::lower_bound(scans.begin(), scans.end(), r.stamp);
    if (it == scans.end() || *it != r.stamp)
      throw InputError(fmt::format("{}: drive record at t={:.6f} matches no scan",
                                   inputs.day.directory.string(), r.stamp));
    r.stamp = inputs.log_stamps[static_cast<std::size_t>(it - scans.begin())];
  }
  std::stable_sort(result.records.begin(), result.records.end(),
                   [](const ScanRecord& a, const ScanRecord& b) { return a.stamp < b.stamp; });
}

LocalizerOptions carmen_localizer_options(LocalizerOptions o) {
  o.update = UpdateMode::kNone;
  // Every scan: the drive clock is strictly increasing, so any positive period makes every scan due.
  o.match_every_m = 1e-6;
  o.match_every_s = 1e-6;
  // Indoor rooms and corridors: points beyond 20 m are few, and the sub-map (radius range + margin) is
  // assembled at every scan: 43 m of radius at 0.05 m cells cost 0.42 ms a scan on aces, 23 m 0.12 ms.
  o.max_point_range_m = 20.0;
  // The integrity monitor judges by the fixed-structure mask and GPS fixes, which these logs do not have.
  o.integrity.enabled = false;
  // The gate never yields: matched at every scan, a run of refusals is the odometry drifting (the filter
  // grows uncertain and takes the next match) or a wrong match, which yielding would jump to. Measured on
  // intel (0.05 m map): yielding after 5 refusals diverged (max 1.25 m from the GMapping poses), never
  // yielding did not (max 0.42 m).
  o.gate_yield_after = std::numeric_limits<std::size_t>::max();
  // Wheel odometry of these robots, measured against the GMapping poses (intel, between poses ~3 s
  // apart): ~6 cm/sqrt(m) along and across, yaw ~0.07 rad/sqrt(m) and ~0.05 rad/sqrt(rad); the car's
  // defaults (1 cm, 1 %) made the filter refuse right matches.
  o.filter.distance_noise_m2_per_m = 0.05 * 0.05;
  o.filter.lateral_noise_m2_per_m = 0.05 * 0.05;
  o.filter.yaw_noise_rad2_per_m = 0.05 * 0.05;
  o.filter.yaw_noise_rad2_per_rad = 0.05 * 0.05;
  // A 180-beam scan constrains the pose less than a VLP-16 revolution: floors of the match's sigma.
  o.matcher.min_sigma_xy_result_m = 0.02;
  o.matcher.min_sigma_yaw_result_rad = 0.005;
  return o;
}

void CarmenLikelihoodOptions::validate() const {
  matcher.validate();
  if (gate_yield_after < 1) throw OptionsError("carmen likelihood: gate_yield_after must be >= 1");
  if (!(field_margin_m > 0.0)) throw OptionsError("carmen likelihood: field_margin_m must be > 0");
}

DriveResult localize_carmen_likelihood(const CarmenInputs& in, const std::filesystem::path& map_dir,
                                       const DriveOptions& options, const CarmenLikelihoodOptions& lf) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  const LocalizerOptions& lo = options.localizer;
  lo.validate();
  lf.validate();
  if (lo.update != UpdateMode::kNone)
    throw OptionsError("the likelihood-field matcher localizes on a fixed map: use --update none");
  if (!options.initial_pose)
    throw InputError(
        fmt::format("{}: no initial pose: localize needs one (--initial-pose)", in.day.directory.string()));
  const DayInputs& day = in.day;
  DriveResult result;
  DriveSummary& s = result.summary;
  s.day = day.name;
  s.update_mode = to_string(lo.update);
  s.truth_source = day.truth_source;
  s.warnings = day.warnings;

  map::TileStore store = map::TileStore::open(map_dir);
  map::TileCacheOptions cache_options = lo.cache;
  cache_options.write_back = false;
  map::TileCache cache(store, cache_options);
  filter::PoseFilter filter(lo.filter);
  std::mt19937_64 rng(lo.seed);
  matching::LikelihoodField field;
  LocalizerCounters& c = s.counters;
  double field_s = 0.0, matching_s = 0.0;
  bool started = false;
  double previous = 0.0;
  std::size_t refused_run = 0, rejection_run = 0;
  const double r2 = lo.max_point_range_m * lo.max_point_range_m;
  std::vector<Point2f> points;
  const double t_begin = day.scans.front().stamp, t_end = day.scans.back().stamp;
  double last_progress = -1.0;
  for (const OccupancyVector& scan : day.scans) {
    if (!started) {
      if (scan.stamp < options.initial_pose->stamp) continue;
      filter.initialize(options.initial_pose->pose, lo.initial_covariance);
      previous = scan.stamp;
      started = true;
    }
    const filter::OdometryIncrement inc = filter::increment_between(day.odometry, previous, scan.stamp);
    if (inc.dt > 0.0 || inc.ds != 0.0 || inc.dyaw != 0.0) filter.predict(inc.ds, inc.dyaw, inc.dt);
    previous = scan.stamp;
    ++c.scans;
    points.clear();
    for (const Point2f& p : scan.points) {
      const double dx = p.x - scan.sensor_origin_car.x, dy = p.y - scan.sensor_origin_car.y;
      if (dx * dx + dy * dy <= r2) points.push_back(p);
    }
    ScanRecord r;
    r.stamp = scan.stamp;
    if (!points.empty()) {
      const Pose2 predicted = filter.pose();
      const auto t0 = Clock::now();
      if (!field.covers({predicted.x, predicted.y}, lo.max_point_range_m + 1.0)) {
        const double radius = lo.max_point_range_m + lf.field_margin_m;
        cache.require_disc({predicted.x, predicted.y}, radius);
        field = matching::LikelihoodField(map::SubMap::assemble(cache, {predicted.x, predicted.y}, radius),
                                          lf.matcher.field);
      }
      const auto t1 = Clock::now();
      const matching::LikelihoodMatch m = matching::match_likelihood_field(
          field, points, predicted, filter.pose_covariance(), lf.matcher, rng);
      field_s += std::chrono::duration<double>(t1 - t0).count();
      matching_s += std::chrono::duration<double>(Clock::now() - t1).count();
      ++c.matches;
      r.matched = true;
      r.index = m.score;
      if (!m.accepted) {
        ++c.rejected_threshold;
      } else {
        filter::PoseUpdate u = filter.update_pose(m.pose, m.covariance);
        if (!u.accepted && ++refused_run >= lf.gate_yield_after && m.score >= lf.yield_min_score) {
          // As the localizer's yield: the match with the innovation added to its covariance, else a restart.
          u = filter.update_pose(m.pose, m.covariance + u.innovation_covariance);
          if (!u.accepted) filter.initialize(m.pose, m.covariance + filter.pose_covariance());
          u.accepted = true;
          ++c.gate_yields;
        }
        if (u.accepted)
          refused_run = 0;
        else
          ++c.rejected_gate;
        r.accepted = u.accepted;
      }
      if (r.accepted) {
        ++c.accepted;
        rejection_run = 0;
      } else {
        c.longest_rejection_run = std::max(c.longest_rejection_run, ++rejection_run);
      }
    }
    r.estimate = filter.pose();
    result.records.push_back(r);
    cache.end_scan();
    if (options.progress) {
      const double f = (scan.stamp - t_begin) / std::max(t_end - t_begin, 1e-9);
      if (f - last_progress >= 0.02) {
        options.progress(f);
        last_progress = f;
      }
    }
  }
  if (!started)
    throw InputError(fmt::format("{}: no scan at or after the initial pose's time", day.directory.string()));
  s.stage_seconds.push_back({"recordings, odometry", day.read_seconds});
  s.stage_seconds.push_back({"likelihood field", field_s});
  s.stage_seconds.push_back({"matching", matching_s});
  s.scans = result.records.size();
  s.drive_duration_s = result.records.back().stamp - result.records.front().stamp;
  s.processing_s = day.read_seconds + day.decode_seconds +
                   std::chrono::duration<double>(Clock::now() - wall_start).count();
  s.real_time_factor = s.processing_s > 0 ? s.drive_duration_s / s.processing_s : 0.0;
  return result;
}

ReferenceComparison compare_with_reference(const std::vector<ScanRecord>& records,
                                           const filter::Trajectory& reference, double divergence_m,
                                           double tolerance_s) {
  ReferenceComparison c;
  std::vector<double> pos, yaw;
  for (const ScanRecord& r : records) {
    const auto i = reference.find(r.stamp, tolerance_s);
    if (!i) continue;
    const Pose2& p = reference[*i].pose;
    const double d = std::hypot(r.estimate.x - p.x, r.estimate.y - p.y);
    pos.push_back(d);
    yaw.push_back(std::abs(normalize_angle(r.estimate.yaw - p.yaw)) * 180.0 / std::numbers::pi);
    if (d > divergence_m) ++c.over_divergence;
  }
  c.compared = pos.size();
  c.position_m = evaluation::summarize(pos);
  c.yaw_deg = evaluation::summarize(yaw);
  return c;
}

}  // namespace perennial::localization
