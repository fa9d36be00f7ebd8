#pragma once
// Raw proprioceptive and GNSS measurements of a drive, as plain value types (paper section III).
// Times are seconds on the dataset's clock; units are SI unless the field says otherwise.
#include <cstdint>

namespace perennial::sensor {

/// CAN wheel speeds, 50 Hz. Speeds in m/s (already scaled by the nominal wheel radius), signed.
struct WheelSpeeds {
  double stamp = 0.0;
  double front_left = 0.0;
  double front_right = 0.0;
  double rear_left = 0.0;
  double rear_right = 0.0;
};

/// IMU sample, 200 Hz: angular rate about the car's z axis [rad/s] (plus x/y for completeness).
struct ImuSample {
  double stamp = 0.0;
  double gyro_x = 0.0;
  double gyro_y = 0.0;
  double gyro_z = 0.0;
};

/// RTK-GPS fix, 1 Hz, of the antenna (not the car origin: see the lever arm in dataset.yaml).
struct GpsFix {
  enum class Quality : std::uint8_t { kNone = 0, kSingle = 1, kDgps = 2, kRtkFixed = 4, kRtkFloat = 5 };
  double stamp = 0.0;
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  double sigma_east_m = 0.0;
  double sigma_north_m = 0.0;
  double sigma_up_m = 0.0;
  Quality quality = Quality::kNone;
};

/// True planar pose of the car origin in the local metric frame (simulation only, for evaluation).
struct TruePose {
  double stamp = 0.0;
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
  double roll = 0.0;
  double pitch = 0.0;
  double yaw = 0.0;
};

}  // namespace perennial::sensor
