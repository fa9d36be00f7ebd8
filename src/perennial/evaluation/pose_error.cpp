#include "perennial/evaluation/pose_error.hpp"

#include <cmath>

namespace perennial::evaluation {

PoseError pose_error(const Pose2& estimate, const Pose2& truth) {
  const double dx = estimate.x - truth.x, dy = estimate.y - truth.y;
  const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
  // R(truth.yaw)^T * (dx, dy): x along the heading, y to the left.
  return {c * dx + s * dy, -s * dx + c * dy, normalize_angle(estimate.yaw - truth.yaw)};
}

TrajectoryErrors compare_to_truth(const filter::Trajectory& estimate, const filter::Trajectory& truth) {
  TrajectoryErrors out;
  for (const filter::TimedPose& p : estimate.poses()) {
    const auto t = truth.at(p.stamp);
    if (!t) {
      ++out.outside_truth;
      continue;
    }
    out.stamps.push_back(p.stamp);
    out.errors.push_back(pose_error(p.pose, *t));
  }
  return out;
}

namespace {
template <class F>
std::vector<double> column(const std::vector<PoseError>& errors, F f) {
  std::vector<double> v;
  v.reserve(errors.size());
  for (const PoseError& e : errors) v.push_back(f(e));
  return v;
}
}  // namespace

std::vector<double> TrajectoryErrors::longitudinal() const {
  return column(errors, [](const PoseError& e) { return e.longitudinal; });
}
std::vector<double> TrajectoryErrors::lateral() const {
  return column(errors, [](const PoseError& e) { return e.lateral; });
}
std::vector<double> TrajectoryErrors::yaw() const {
  return column(errors, [](const PoseError& e) { return e.yaw; });
}

}  // namespace perennial::evaluation
