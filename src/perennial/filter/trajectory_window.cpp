#include "perennial/filter/trajectory_window.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "perennial/core/error.hpp"

namespace perennial::filter {

void TrajectoryWindow::push(const TimedPose& p, const Eigen::Matrix3d* covariance) {
  if (pushed_ == 0) with_covariance_ = covariance != nullptr;
  if ((covariance != nullptr) != with_covariance_)
    throw InputError(
        fmt::format("trajectory: pose {} (t={}) has a covariance unlike the others", pushed_, p.stamp));
  if (!std::isfinite(p.stamp) || !std::isfinite(p.pose.x) || !std::isfinite(p.pose.y) ||
      !std::isfinite(p.pose.yaw))
    throw InputError(fmt::format("trajectory: non-finite pose {} (t={})", pushed_, p.stamp));
  if (!poses_.empty() && !(p.stamp > poses_.back().stamp))
    throw InputError(fmt::format("trajectory: stamp {:.6f} of pose {} is not after {:.6f}", p.stamp, pushed_,
                                 poses_.back().stamp));
  poses_.push_back(p);
  if (covariance != nullptr) covariances_.push_back(*covariance);
  ++pushed_;
}

void TrajectoryWindow::forget_before(double t) {
  while (poses_.size() >= 2 && poses_[1].stamp <= t) {
    poses_.pop_front();
    if (!covariances_.empty()) covariances_.pop_front();
    forgot_ = true;
  }
}

// Trajectory::bracket_or_clamp on the poses held: the same bracket, so the same arithmetic.
std::optional<TrajectoryWindow::Bracket> TrajectoryWindow::bracket(double t,
                                                                   Extrapolation extrapolation) const {
  if (poses_.empty()) return std::nullopt;
  if (forgot_ && t < poses_.front().stamp)
    throw std::logic_error(fmt::format("trajectory window: t={:.6f} is before the poses held (from {:.6f})",
                                       t, poses_.front().stamp));
  if (t >= poses_.front().stamp && t <= poses_.back().stamp) {
    const auto it = std::upper_bound(poses_.begin(), poses_.end(), t,
                                     [](double v, const TimedPose& p) { return v < p.stamp; });
    const auto upper = static_cast<std::size_t>(it - poses_.begin());
    if (upper == poses_.size()) return Bracket{upper - 1, upper - 1, 0.0};
    const std::size_t lower = upper - 1;
    return Bracket{lower, upper, (t - poses_[lower].stamp) / (poses_[upper].stamp - poses_[lower].stamp)};
  }
  if (extrapolation == Extrapolation::kNone || std::isnan(t)) return std::nullopt;
  const std::size_t i = t < poses_.front().stamp ? 0 : poses_.size() - 1;
  return Bracket{i, i, 0.0};
}

std::optional<Pose2> TrajectoryWindow::at(double t, Extrapolation extrapolation) const {
  const auto b = bracket(t, extrapolation);
  if (!b) return std::nullopt;
  return interpolate(poses_[b->lower].pose, poses_[b->upper].pose, b->u);
}

std::optional<Eigen::Matrix3d> TrajectoryWindow::covariance_at(double t, Extrapolation extrapolation) const {
  if (covariances_.empty()) return std::nullopt;
  const auto b = bracket(t, extrapolation);
  if (!b) return std::nullopt;
  return ((1.0 - b->u) * covariances_[b->lower] + b->u * covariances_[b->upper]).eval();
}

}  // namespace perennial::filter
