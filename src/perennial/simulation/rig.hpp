#pragma once
// The recording car and its sensors: a Renault Zoe with a VLP-16 on a roof bracket, an IMU, an RTK-GPS
// antenna on the roof and the CAN wheel speeds. Car frame: rear-axle centre on the ground, x forward,
// y left, z up. Everything here is written to each day's dataset.yaml.
#include <array>
#include <cmath>

#include "perennial/sensor/dataset/day_dataset.hpp"

namespace perennial::simulation {

struct SensorRig {
  sensor::VehicleGeometry geometry;  ///< Zoe: 4.084 x 1.73 x 1.562 m, wheelbase 2.588 m, track 1.511 m
  /// VLP-16 on a bracket 0.29 m above the roof, with small mounting errors (known by calibration).
  sensor::Extrinsics T_car_lidar{0.50, 0.00, 1.85, 0.0035, -0.0060, 0.0087};
  sensor::Extrinsics T_car_imu{1.00, 0.00, 0.45, 0.0, 0.0, 0.0};
  sensor::Vec3d gps_antenna_car{1.00, 0.00, 1.60};
  sensor::SensorSpec spec;
  double wheel_speed_white_noise_mps = 0.01;  ///< CAN speed jitter (tooth counting), 1 sigma
  double wheel_tyre_radius_sigma = 0.001;     ///< per-wheel relative radius difference, 1 sigma
  double gps_error_correlation_s = 20.0;      ///< RTK error is a Gauss-Markov process with this time constant
  double gps_float_sigma_m = 0.15;            ///< horizontal sigma in RTK float
  double gps_refix_time_s = 8.0;              ///< clear sky needed to get back from float to fixed
};

/// Rotation matrix (row-major) R = Rz(yaw) Ry(pitch) Rx(roll).
inline std::array<double, 9> rotation_rpy(double roll, double pitch, double yaw) {
  const double cr = std::cos(roll), sr = std::sin(roll), cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  return {cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
          sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
          -sp,     cp * sr,                cp * cr};
}

inline std::array<double, 9> multiply(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

}  // namespace perennial::simulation
