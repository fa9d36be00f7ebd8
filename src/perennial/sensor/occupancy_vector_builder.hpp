#pragma once
// Turns one LiDAR revolution into the paper's occupancy vector (section III-B): every point is moved into
// the car frame at one reference instant (motion compensation with the odometry), optionally levelled
// with the body roll/pitch, kept when it lies in the height band and the range band, and projected onto
// the ground plane.
#include <Eigen/Geometry>
#include <functional>

#include "perennial/core/occupancy_vector.hpp"
#include "perennial/core/pose2.hpp"
#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_calibration.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

namespace perennial::sensor {

/// Which instant of the sweep the output is expressed at (OccupancyVector::stamp).
enum class SweepReference : std::uint8_t {
  kLastPoint,  ///< the newest point: no extrapolation is needed when the sweep has just arrived
  kFirstPoint,
  kMiddle,  ///< halfway between first and last point: the smallest average correction
};

struct OccupancyVectorOptions {
  double min_height_m = 0.5;  ///< car-frame z (origin on the ground): drops the ground, kerbs and low clutter
  double max_height_m = 1.7;  ///< drops canopies and roofs that a car passes under
  double min_range_m = 1.0;   ///< sensor range: drops returns from the car itself
  double max_range_m = 100.0;  ///< far returns are sparse and blurred by the beam width
  SweepReference reference = SweepReference::kLastPoint;
  /// The car's own body in the car frame (x from min to max, |y| up to half width): returns from the
  /// roof and bonnet fall there and move with the car, so they are dropped. An empty box disables it.
  double ego_min_x_m = 0.0;
  double ego_max_x_m = 0.0;
  double ego_half_width_m = 0.0;
  bool motion_compensation = true;  ///< false: every point is taken as seen at the reference instant
};

/// Per laser and azimuth sector, the distances at which a return can pass the options' range and height
/// band (with margin_m to spare) and fall outside the car's body box, for Vlp16DecoderOptions::laser_windows:
/// the decoder then makes points of those returns only and build() gives the same occupancy vector from
/// far fewer points (the body box makes the windows depend on the azimuth; without one, `sectors` may be 1).
/// The bounds hold for the mount T_car_lidar (its tilt included) on a level car, so they are only for builds
/// without roll_pitch_at, whose levelling could tilt other returns into the band.
LaserRangeWindows band_range_windows(const Vlp16Calibration& calibration,
                                     const OccupancyVectorOptions& options,
                                     const Eigen::Isometry3d& T_car_lidar, double margin_m = 0.05,
                                     int sectors = 720);

/// The car's planar pose in the odometry frame at a time, T_odom_car(t).
using PlanarPoseAt = std::function<Pose2(double t)>;
struct RollPitch {
  double roll = 0.0;   ///< rotation about the car's x axis [rad]
  double pitch = 0.0;  ///< rotation about the car's y axis [rad] (positive = nose down, right-handed)
};
/// The body attitude at a time; the car frame is levelled with R = Ry(pitch) * Rx(roll).
using RollPitchAt = std::function<RollPitch(double t)>;

class OccupancyVectorBuilder {
 public:
  /// T_car_lidar maps sensor-frame points into the car frame (origin on the ground, x forward, z up).
  /// Throws perennial::OptionsError on inconsistent options.
  OccupancyVectorBuilder(const OccupancyVectorOptions& options, const Eigen::Isometry3d& T_car_lidar);

  /// pose_at is needed when motion_compensation is on; roll_pitch_at may be empty (flat ground assumed).
  /// The result's pose_covariance is left zero for the caller to fill.
  [[nodiscard]] OccupancyVector build(const LidarRevolution& revolution, const PlanarPoseAt& pose_at,
                                      const RollPitchAt& roll_pitch_at = {}) const;

  /// The instant the occupancy vector of `revolution` is expressed at (its stamp), without building it.
  [[nodiscard]] double reference_time(const LidarRevolution& revolution) const;
  [[nodiscard]] const OccupancyVectorOptions& options() const { return options_; }

 private:
  OccupancyVectorOptions options_;
  Eigen::Isometry3d T_car_lidar_;
};

}  // namespace perennial::sensor
