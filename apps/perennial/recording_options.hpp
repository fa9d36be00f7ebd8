#pragma once
// The options of a recorded drive shared by the commands that read one (localize, build-map,
// groundtruth, inspect): which topics, which car frame, a calibration file, a georeference.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>
#include <string>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"

namespace perennial::cli {

struct RecordingArgs {
  sensor::recording::RecordingOptions options;
  std::string calibration;
  std::string origin;

  /// The options as given; OptionsError on a malformed --origin.
  [[nodiscard]] sensor::recording::RecordingOptions resolved() const {
    sensor::recording::RecordingOptions o = options;
    if (!calibration.empty()) o.calibration = calibration;
    if (!origin.empty()) {
      GeoPoint p;
      char tail = 0;
      if (std::sscanf(origin.c_str(), "%lf,%lf,%lf%c", &p.latitude_deg, &p.longitude_deg, &p.altitude_m,
                      &tail) != 3)
        throw OptionsError(
            fmt::format("--origin '{}' is not LAT,LON,ALT (degrees, degrees, metres)", origin));
      o.origin = p;
    }
    return o;
  }
};

inline constexpr const char* kRecordingGroup = "Recordings (ROS bags, MCAP)";

/// --lidar-topic, --odom-topic, --imu-topic, --gnss-topic: which streams, where a recording has several.
inline void add_topic_options(CLI::App* cmd, RecordingArgs& a) {
  auto& o = a.options;
  const char* g = kRecordingGroup;
  cmd->add_option("--lidar-topic", o.lidar_topic,
                  "LiDAR topic (VelodyneScan or PointCloud2) where there are several")
      ->group(g);
  cmd->add_option("--odom-topic", o.odom_topic,
                  "Wheel odometry topic (nav_msgs/Odometry) where there are several")
      ->group(g);
  cmd->add_option("--imu-topic", o.imu_topic, "IMU topic (sensor_msgs/Imu) where there are several")
      ->group(g);
  cmd->add_option("--gnss-topic", o.gnss_topic, "GNSS topic (sensor_msgs/NavSatFix) where there are several")
      ->group(g);
}

/// --base-frame, --calibration: where the extrinsics come from.
inline void add_calibration_options(CLI::App* cmd, RecordingArgs& a) {
  const char* g = kRecordingGroup;
  cmd->add_option("--base-frame", a.options.base_frame, "The car frame of /tf_static")
      ->capture_default_str()
      ->group(g);
  cmd->add_option(
         "--calibration", a.calibration,
         "YAML with T_car_lidar, T_car_imu, gps_antenna_car, vehicle (dataset.yaml's keys) instead of "
         "/tf_static")
      ->group(g);
}

/// --origin: the georeference of a recording's local frame (not for localize: the map's is used).
inline void add_origin_option(CLI::App* cmd, RecordingArgs& a) {
  cmd->add_option("--origin", a.origin,
                  "LAT,LON,ALT: georeference of the local frame (default: the first usable GNSS fix)")
      ->group(kRecordingGroup);
}

/// A day folder or a CARMEN log takes none of the options above.
inline void refuse_recording_options(const RecordingArgs& a, const std::string& input, const char* kind) {
  if (a.options.any_message_option() || !a.origin.empty() || !a.calibration.empty())
    throw OptionsError(
        fmt::format("{}: a {} takes none of --lidar-topic, --odom-topic, --imu-topic, --gnss-topic, "
                    "--base-frame, --calibration, --origin (they are for ROS bags and MCAP files)",
                    input, kind));
}

}  // namespace perennial::cli
