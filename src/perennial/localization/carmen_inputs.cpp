#include "perennial/localization/carmen_inputs.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "perennial/core/error.hpp"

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

}  // namespace

CarmenInputs carmen_inputs_from_log(const mapping::CarmenLog& log, const std::filesystem::path& source,
                                    const LocalizerOptions& options) {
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
  in.scans.reserve(log.scans.size());
  in.odometry.reserve(log.scans.size() - 1);
  for (std::size_t i = 0; i < log.scans.size(); ++i) {
    OccupancyVector v = log.scans[i].scan;
    v.stamp = clock[i];
    in.scans.push_back(std::move(v));
    if (i > 0) in.odometry.push_back(step_between(odometry[i - 1], odometry[i], clock[i - 1], clock[i]));
  }
  if (out.stamps_retimed > 0)
    in.warnings.push_back(fmt::format(
        "{} scans stamped out of order: the drive follows the file order, on a clock interpolated for them; "
        "trajectory.tum has every scan at its own stamp, sorted",
        out.stamps_retimed));
  if (out.odometry_from_odom_messages)
    in.warnings.push_back(
        "the laser messages carry no odometry pose: ODOM messages interpolated at the scans");
  return out;
}

CarmenInputs load_carmen_inputs(const std::filesystem::path& log_file, const LocalizerOptions& options,
                                const mapping::CarmenReadOptions& read) {
  const auto t0 = std::chrono::steady_clock::now();
  const mapping::CarmenLog log = mapping::read_carmen_log(log_file, read, /*require_odometry=*/true);
  CarmenInputs in = carmen_inputs_from_log(log, log_file, options);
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
  const std::vector<OccupancyVector>& scans = inputs.day.scans;
  for (ScanRecord& r : result.records) {
    const auto it = std::lower_bound(scans.begin(), scans.end(), r.stamp,
                                     [](const OccupancyVector& v, double t) { return v.stamp < t; });
    if (it == scans.end() || it->stamp != r.stamp)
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
