#pragma once
// Localization error as the paper reports it (results, section VII: lateral and longitudinal error statistics
// per dataset): the position error split into a longitudinal part (along the true heading) and a lateral part
// (to the left of it), plus the yaw error.
#include <cstddef>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/filter/trajectory.hpp"

namespace perennial::evaluation {

struct PoseError {
  double longitudinal = 0.0;  ///< (estimate - truth) along the true heading, + ahead [m]
  double lateral = 0.0;       ///< (estimate - truth) perpendicular, + to the left of the true heading [m]
  double yaw = 0.0;           ///< estimate yaw - true yaw, wrapped to (-pi, pi] [rad]
};

/// The error vector (estimate - truth) expressed in the TRUE car frame.
[[nodiscard]] PoseError pose_error(const Pose2& estimate, const Pose2& truth);

struct TrajectoryErrors {
  std::vector<double> stamps;     ///< estimate stamps that could be compared [s]
  std::vector<PoseError> errors;  ///< one per stamp
  std::size_t outside_truth = 0;  ///< estimate poses with no truth at their time (not interpolable)
  [[nodiscard]] std::vector<double> longitudinal() const;
  [[nodiscard]] std::vector<double> lateral() const;
  [[nodiscard]] std::vector<double> yaw() const;
};

/// Compares every estimate pose with the truth interpolated at its stamp (no extrapolation).
[[nodiscard]] TrajectoryErrors compare_to_truth(const filter::Trajectory& estimate,
                                                const filter::Trajectory& truth);

}  // namespace perennial::evaluation
