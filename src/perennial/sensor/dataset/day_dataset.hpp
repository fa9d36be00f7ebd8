#pragma once
// One day folder of the campaign: dataset.yaml (what, when, where, calibration, rates, noise, files) next
// to the recordings (lidar.pcap, wheel_speeds.csv, imu.csv, gps.csv and, for simulated days, true_pose.csv).
// The localization pipeline reads days only through load_day_dataset() + the CSV readers of csv_io.hpp.
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "perennial/core/georeference.hpp"
#include "perennial/sensor/measurements.hpp"

namespace perennial::sensor {

/// A rigid transform T_parent_child in 3D: translation [m] and roll/pitch/yaw [rad], with
/// R = Rz(yaw) * Ry(pitch) * Rx(roll) (a child point p maps to R p + t in the parent frame).
struct Extrinsics {
  double x = 0.0, y = 0.0, z = 0.0;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  /// The same transform as a matrix (R = Rz(yaw) Ry(pitch) Rx(roll), then the translation).
  [[nodiscard]] Eigen::Isometry3d isometry() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                  Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, z);
    return T;
  }
};

struct Vec3d {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// The recording vehicle. Car frame: origin at the rear-axle centre on the ground, x forward, y left, z up.
struct VehicleGeometry {
  double wheelbase_m = 2.588;  ///< rear to front axle
  double track_m = 1.511;      ///< left to right wheel centres
  double length_m = 4.084;     ///< body length
  double width_m = 1.730;      ///< body width (no mirrors)
  double height_m = 1.562;     ///< roof height
  double rear_overhang_m =
      0.656;  ///< body behind the rear axle (the body spans x in [-rear_overhang, length-rear_overhang])
};

/// Sensor rates [Hz] and the noise figures the recordings were made (or simulated) with.
struct SensorSpec {
  double wheel_speed_rate_hz = 50.0;
  double imu_rate_hz = 200.0;
  double gps_rate_hz = 1.0;
  double lidar_rpm = 600.0;
  double wheel_speed_resolution_mps = 0.01 / 3.6;   ///< CAN quantum (0.01 km/h)
  double wheel_speed_scale_sigma = 0.003;           ///< per-day relative scale error (1 sigma)
  double gyro_noise_density_radps_rthz = 1.75e-4;   ///< white noise [rad/s/sqrt(Hz)]
  double gyro_bias_sigma_radps = 1.0e-3;            ///< per-day initial bias (1 sigma)
  double gyro_bias_random_walk_radps_rts = 2.0e-5;  ///< bias random walk [rad/s/sqrt(s)]
  double gps_sigma_horizontal_m = 0.015;            ///< RTK fixed, 1 sigma per axis
  double gps_sigma_vertical_m = 0.03;
  double lidar_range_noise_m = 0.015;  ///< 1 sigma
  double lidar_max_range_m = 100.0;
};

/// File names of the recordings, as absolute paths (dataset.yaml stores them relative to its folder).
struct DayFiles {
  std::filesystem::path lidar_pcap;
  std::filesystem::path wheel_speeds;
  std::filesystem::path imu;
  std::filesystem::path gps;
  std::optional<std::filesystem::path> true_pose;  ///< simulated days only
};

struct DayDataset {
  std::filesystem::path directory;  ///< the day folder
  int day = 0;                      ///< 1-based day number of the campaign
  std::string local_time;  ///< ISO 8601 local date/time of the drive start, e.g. 2021-04-06T08:00:00+02:00
  double start_time_unix_s = 0.0;  ///< absolute UNIX time of the first sample [s]; all stamps are UNIX time
  double end_time_unix_s = 0.0;
  bool simulated = false;
  GeoPoint origin;          ///< georeference of the local metric frame (ENU tangent at origin)
  Extrinsics T_car_lidar;   ///< VLP-16 frame in the car frame (VLP-16 frame: see docs/world-format.md)
  Extrinsics T_car_imu;     ///< IMU axes in the car frame
  Vec3d gps_antenna_car_m;  ///< GPS antenna phase centre in the car frame (lever arm)
  VehicleGeometry vehicle;
  SensorSpec sensors;
  DayFiles files;
  [[nodiscard]] Georeference georeference() const { return Georeference(origin); }
};

/// Reads `dir/dataset.yaml`; throws perennial::InputError naming the file (and key) if it is missing,
/// malformed or names a recording that does not exist.
DayDataset load_day_dataset(const std::filesystem::path& dir);
/// Writes `dataset.yaml` into `dataset.directory` (file names stored relative to it).
void write_day_dataset(const DayDataset& dataset);

/// All recordings of a day read with the strict CSV readers (the pcap stays a path: files.lidar_pcap).
struct DayRecordings {
  std::vector<WheelSpeeds> wheel_speeds;
  std::vector<ImuSample> imu;
  std::vector<GpsFix> gps;
  std::vector<TruePose> true_pose;  ///< empty unless the day has one
};
DayRecordings load_day_recordings(const DayDataset& dataset);

}  // namespace perennial::sensor
