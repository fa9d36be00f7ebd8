#include "perennial/filter/trajectory.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::filter {

Trajectory::Trajectory(std::vector<TimedPose> poses, std::vector<Eigen::Matrix3d> covariances)
    : poses_(std::move(poses)), covariances_(std::move(covariances)) {
  if (!covariances_.empty() && covariances_.size() != poses_.size())
    throw InputError(
        fmt::format("trajectory: {} covariances for {} poses", covariances_.size(), poses_.size()));
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const TimedPose& p = poses_[i];
    if (!std::isfinite(p.stamp) || !std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) ||
        !std::isfinite(p.pose.yaw))
      throw InputError(fmt::format("trajectory: non-finite pose {} (t={})", i, p.stamp));
    if (i > 0 && !(p.stamp > poses_[i - 1].stamp))
      throw InputError(fmt::format("trajectory: stamp {:.6f} of pose {} is not after {:.6f}", p.stamp, i,
                                   poses_[i - 1].stamp));
  }
}

std::optional<Trajectory::Bracket> Trajectory::bracket(double t) const {
  if (poses_.empty() || !(t >= poses_.front().stamp) || !(t <= poses_.back().stamp)) return std::nullopt;
  const auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                                   [](double v, const TimedPose& p) { return v < p.stamp; });
  const std::size_t upper = static_cast<std::size_t>(it - poses_.begin());
  if (upper == poses_.size()) return Bracket{upper - 1, upper - 1, 0.0};  // t == end_time()
  const std::size_t lower = upper - 1;
  return Bracket{lower, upper, (t - poses_[lower].stamp) / (poses_[upper].stamp - poses_[lower].stamp)};
}

std::optional<Trajectory::Bracket> Trajectory::bracket_or_clamp(double t, Extrapolation extrapolation) const {
  if (poses_.empty()) return std::nullopt;
  if (auto b = bracket(t)) return b;
  if (extrapolation == Extrapolation::kNone || std::isnan(t)) return std::nullopt;
  const std::size_t i = t < poses_.front().stamp ? 0 : poses_.size() - 1;
  return Bracket{i, i, 0.0};
}

std::optional<std::size_t> Trajectory::find(double t, double tolerance_s) const {
  if (poses_.empty()) return std::nullopt;
  const auto it = std::lower_bound(poses_.begin(), poses_.end(), t,
                                   [](const TimedPose& p, double v) { return p.stamp < v; });
  std::optional<std::size_t> best;
  double best_distance = tolerance_s;
  for (auto candidate : {it - 1, it}) {
    if (candidate < poses_.begin() || candidate >= poses_.end()) continue;
    const double d = std::abs(candidate->stamp - t);
    if (d <= best_distance) {
      best_distance = d;
      best = static_cast<std::size_t>(candidate - poses_.begin());
    }
  }
  return best;
}

std::optional<Pose2> Trajectory::at(double t, Extrapolation extrapolation) const {
  const auto b = bracket_or_clamp(t, extrapolation);
  if (!b) return std::nullopt;
  return interpolate(poses_[b->lower].pose, poses_[b->upper].pose, b->u);
}

std::optional<Eigen::Matrix3d> Trajectory::covariance_at(double t, Extrapolation extrapolation) const {
  if (covariances_.empty()) return std::nullopt;
  const auto b = bracket_or_clamp(t, extrapolation);
  if (!b) return std::nullopt;
  return ((1.0 - b->u) * covariances_[b->lower] + b->u * covariances_[b->upper]).eval();
}

BuiltTrajectory build_trajectory(std::vector<TrajectoryRow> rows, const TrajectoryBuildOptions& options) {
  BuiltTrajectory out;
  out.report.input_rows = rows.size();
  std::size_t with_covariance = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const TrajectoryRow& r = rows[i];
    if (!std::isfinite(r.stamp) || !std::isfinite(r.pose.x) || !std::isfinite(r.pose.y) ||
        !std::isfinite(r.pose.yaw))
      throw InputError(fmt::format("trajectory: non-finite row {} (t={})", i, r.stamp));
    if (i > 0 && r.stamp < rows[i - 1].stamp) ++out.report.out_of_order;
    if (r.covariance) ++with_covariance;
  }
  if (with_covariance != 0 && with_covariance != rows.size())
    throw InputError(fmt::format("trajectory: {} of {} rows have a covariance (all or none)", with_covariance,
                                 rows.size()));
  std::stable_sort(rows.begin(), rows.end(),
                   [](const TrajectoryRow& a, const TrajectoryRow& b) { return a.stamp < b.stamp; });
  std::vector<TimedPose> poses;
  std::vector<Eigen::Matrix3d> covariances;
  poses.reserve(rows.size());
  for (const TrajectoryRow& r : rows) {
    if (!poses.empty() && r.stamp - poses.back().stamp <= options.duplicate_tolerance_s) {
      ++out.report.duplicates;
      continue;
    }
    if (!poses.empty() && r.stamp - poses.back().stamp > options.gap_threshold_s)
      out.report.gaps.push_back({poses.back().stamp, r.stamp});
    poses.push_back({r.stamp, {r.pose.x, r.pose.y, normalize_angle(r.pose.yaw)}});
    if (r.covariance) covariances.push_back(*r.covariance);
  }
  out.report.kept = poses.size();
  out.trajectory = Trajectory(std::move(poses), std::move(covariances));
  return out;
}

BuiltTrajectory build_trajectory(const std::vector<TimedPose>& rows, const TrajectoryBuildOptions& options) {
  std::vector<TrajectoryRow> r;
  r.reserve(rows.size());
  for (const TimedPose& p : rows) r.push_back({p.stamp, p.pose, std::nullopt});
  return build_trajectory(std::move(r), options);
}

}  // namespace perennial::filter
