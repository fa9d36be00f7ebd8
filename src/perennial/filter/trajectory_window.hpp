#pragma once
// The recent part of a trajectory that arrives in time order (a drive streamed rather than loaded): at()
// and covariance_at() give what Trajectory's give on the whole trajectory, for the times the window still
// holds and once it covers them (a later pose is held, or none will come).
#include <Eigen/Core>
#include <cstddef>
#include <deque>
#include <optional>

#include "perennial/filter/timed_pose.hpp"
#include "perennial/filter/trajectory.hpp"

namespace perennial::filter {

class TrajectoryWindow {
 public:
  /// Appends a pose; stamps finite and strictly increasing, a covariance with every pose or with none
  /// (perennial::InputError as Trajectory's constructor, counting the poses from the first one pushed).
  void push(const TimedPose& pose, const Eigen::Matrix3d* covariance = nullptr);
  /// No pose will follow.
  void close() { closed_ = true; }
  [[nodiscard]] bool closed() const { return closed_; }
  /// Whether at(t) is final: a pose after t is held, or none will come.
  [[nodiscard]] bool covers(double t) const {
    return closed_ || (!poses_.empty() && poses_.back().stamp > t);
  }
  /// Forgets the poses no query at t or later needs (the last one at or before t stays).
  void forget_before(double t);

  /// As Trajectory::at / covariance_at. A query before a forgotten pose is a caller's bug: std::logic_error.
  [[nodiscard]] std::optional<Pose2> at(double t, Extrapolation extrapolation = Extrapolation::kNone) const;
  [[nodiscard]] std::optional<Eigen::Matrix3d> covariance_at(
      double t, Extrapolation extrapolation = Extrapolation::kNone) const;

  [[nodiscard]] bool empty() const { return poses_.empty(); }
  [[nodiscard]] std::size_t size() const { return poses_.size(); }  ///< held now
  [[nodiscard]] std::size_t pushed() const { return pushed_; }
  [[nodiscard]] const TimedPose& back() const { return poses_.back(); }

 private:
  struct Bracket {
    std::size_t lower, upper;
    double u;
  };
  [[nodiscard]] std::optional<Bracket> bracket(double t, Extrapolation extrapolation) const;

  std::deque<TimedPose> poses_;
  std::deque<Eigen::Matrix3d> covariances_;
  std::size_t pushed_ = 0;
  bool forgot_ = false;  // poses_.front() is not the trajectory's first pose
  bool closed_ = false;
  bool with_covariance_ = false;
};

}  // namespace perennial::filter
