#pragma once
// Small value types shared by the filter and evaluation stages: a stamped planar pose and a time gap.
#include "perennial/core/pose2.hpp"

namespace perennial::filter {

/// A pose of the car origin in the map (local ENU) frame at a time [s on the dataset clock].
struct TimedPose {
  double stamp = 0.0;
  Pose2 pose{};
};

/// An interval with no data in some stream (odometry gap, GPS dropout, hole in a trajectory) [s].
struct TimeGap {
  double start = 0.0;  ///< stamp of the last sample before the gap
  double end = 0.0;    ///< stamp of the first sample after the gap
  [[nodiscard]] double duration() const { return end - start; }
};

}  // namespace perennial::filter
