#include "perennial/mapping/carmen_motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "perennial/core/error.hpp"
#include "perennial/filter/trajectory.hpp"

namespace perennial::mapping {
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

/// The drive clock (header): stamps on the longest increasing run kept, the others interpolated (by
/// position in the file) between their kept neighbours, or 1 ms apart before the first / after the last.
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

/// The mean tv of the messages stamped in [t0, t1] (sorted by stamp), else of the one nearest to the
/// middle of the interval.
double mean_tv(const std::vector<CarmenOdometry>& v, double t0, double t1) {
  const auto by_stamp = [](const CarmenOdometry& a, double t) { return a.stamp < t; };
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

CarmenMotion carmen_motion(const CarmenLog& log, const std::string& source, bool require_odometry) {
  if (log.scans.size() < 2)
    throw InputError(
        fmt::format("{}: {} laser scan(s): a drive needs at least two", source, log.scans.size()));
  CarmenMotion out;
  // The odometry of every scan: the pose its laser message carries (the logger's odometry at the scan
  // itself), or, in a log whose laser messages carry none, the ODOM messages interpolated at its stamp.
  const bool laser_poses = std::any_of(log.scans.begin(), log.scans.end(), [](const CarmenScan& s) {
    return s.odometry.x != 0.0 || s.odometry.y != 0.0 || s.odometry.yaw != 0.0;
  });
  std::vector<Pose2> raw(log.scans.size());
  if (laser_poses || (!require_odometry && log.odometry.size() < 2)) {
    for (std::size_t i = 0; i < log.scans.size(); ++i) raw[i] = log.scans[i].odometry;
  } else {
    if (log.odometry.size() < 2)
      throw InputError(
          fmt::format("{}: no odometry: the laser messages carry no pose and there are {} ODOM messages",
                      source, log.odometry.size()));
    std::vector<filter::TimedPose> rows;
    rows.reserve(log.odometry.size());
    for (const CarmenOdometry& o : log.odometry) rows.push_back({o.stamp, o.pose});
    const filter::Trajectory odom = filter::build_trajectory(rows).trajectory;
    for (std::size_t i = 0; i < log.scans.size(); ++i)
      raw[i] = *odom.at(log.scans[i].stamp, filter::Extrapolation::kClamp);
    out.odometry_from_odom_messages = true;
  }

  std::vector<double> stamps;
  stamps.reserve(log.scans.size());
  for (const CarmenScan& s : log.scans) stamps.push_back(s.stamp);
  out.clock = drive_clock(stamps, out.stamps_retimed);
  // The reverse fix (header): only when the log reports velocities at all.
  std::vector<CarmenOdometry> tv(log.odometry);
  std::stable_sort(tv.begin(), tv.end(),
                   [](const CarmenOdometry& a, const CarmenOdometry& b) { return a.stamp < b.stamp; });
  const bool has_tv = std::any_of(tv.begin(), tv.end(), [](const CarmenOdometry& o) { return o.tv != 0.0; });
  constexpr double kMinSpeed = 0.01;  // [m/s] below this the direction is not trusted
  out.steps.reserve(log.scans.size() - 1);
  out.odometry.reserve(log.scans.size());
  out.odometry.push_back(raw[0]);
  // The poses driven backwards where a step is: T_odom_robot = correction * raw, the correction changing
  // at each reversed step only (the other poses stay the logged ones exactly).
  Pose2 correction;
  bool corrected = false;
  for (std::size_t i = 1; i < log.scans.size(); ++i) {
    filter::OdometryStep step = step_between(raw[i - 1], raw[i], out.clock[i - 1], out.clock[i]);
    bool reversed = false;
    if (has_tv) {
      const double speed = mean_tv(tv, stamps[i - 1], stamps[i]);
      const double signed_ds = speed < -kMinSpeed  ? -std::abs(step.ds)
                               : speed > kMinSpeed ? std::abs(step.ds)
                                                   : step.ds;
      reversed = signed_ds != step.ds && step.ds != 0.0;
      if (reversed) ++out.steps_reversed;
      step.ds = signed_ds;
    }
    out.steps.push_back(step);
    if (reversed) {
      const Pose2 d = raw[i - 1].inverse().compose(raw[i]);
      out.odometry.push_back(out.odometry.back().compose(Pose2{-d.x, -d.y, d.yaw}));
      correction = out.odometry.back().compose(raw[i].inverse());
      corrected = true;
    } else {
      out.odometry.push_back(corrected ? correction.compose(raw[i]) : raw[i]);
    }
  }
  return out;
}

std::size_t scan_at_drive_time(const CarmenMotion& motion, double t) {
  const auto it = std::lower_bound(motion.clock.begin(), motion.clock.end(), t);
  if (it == motion.clock.end() || *it != t) return static_cast<std::size_t>(-1);
  return static_cast<std::size_t>(it - motion.clock.begin());
}

}  // namespace perennial::mapping
