#pragma once
// The occupancy vector of the paper (section III-B): one LiDAR revolution kept in the height band and
// projected onto the ground plane, as 2D points in the car frame.
#include <Eigen/Core>
#include <vector>

#include "perennial/core/pose2.hpp"

namespace perennial {

/// A 2D point in metres; float keeps the hot matching loop compact (0.1 m cells need far less precision).
struct Point2f {
  float x = 0.0f;
  float y = 0.0f;
};

struct OccupancyVector {
  double stamp = 0.0;           ///< time of the revolution's reference instant [s]
  std::vector<Point2f> points;  ///< hits in the car frame [m]
  Vec2 sensor_origin_car{};     ///< where the rays start, in the car frame [m] (LiDAR mount)
  /// Per point (or empty: 0 for all): the fraction of the sensor -> point segment after which the beam is
  /// inside the height band. Before it the beam passed above (or below) the band -- over a parked car, say --
  /// and observed nothing about the 2D map there, so the map update frees cells only after it.
  std::vector<float> free_from;
  Eigen::Matrix3d pose_covariance = Eigen::Matrix3d::Zero();  ///< of the car pose at `stamp` (x, y, yaw)
};

}  // namespace perennial
