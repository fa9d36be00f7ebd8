#pragma once
// The ROS message types perennial reads from (and the simulator writes to) a recording, as plain structs,
// with their decoding from and encoding to either serialization: ROS 1 (little-endian, uint32-prefixed
// strings and arrays, packed) and CDR (ROS 2: 4-byte encapsulation header, little- or big-endian, each
// primitive aligned to its size from the end of the header, strings with a terminating NUL).
// Field names follow the .msg files; covariances are row-major. A ROS 2 header has no seq (0 here).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "perennial/sensor/recording/message_log.hpp"

namespace perennial::sensor::recording {

struct Time {
  std::int64_t sec = 0;  ///< ROS 1: uint32; ROS 2 builtin_interfaces/Time: int32
  std::uint32_t nsec = 0;
  [[nodiscard]] double seconds() const { return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec); }
  /// Nearest representable time (nsec in [0, 1e9)).
  static Time from_seconds(double s);
};

struct Header {
  std::uint32_t seq = 0;  ///< ROS 1 only
  Time stamp;
  std::string frame_id;
};

struct Vector3 {
  double x = 0.0, y = 0.0, z = 0.0;
};
struct Quaternion {
  double x = 0.0, y = 0.0, z = 0.0, w = 1.0;
};

/// sensor_msgs/PointField
struct PointField {
  enum Type : std::uint8_t {
    kInt8 = 1,
    kUint8 = 2,
    kInt16 = 3,
    kUint16 = 4,
    kInt32 = 5,
    kUint32 = 6,
    kFloat32 = 7,
    kFloat64 = 8
  };
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

/// sensor_msgs/PointCloud2
struct PointCloud2 {
  Header header;
  std::uint32_t height = 0;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = false;
};

/// velodyne_msgs/VelodynePacket: one raw 1206-byte UDP payload and its receive time.
struct VelodynePacket {
  Time stamp;
  std::array<std::uint8_t, 1206> data{};
};
/// velodyne_msgs/VelodyneScan: the packets of one revolution.
struct VelodyneScan {
  Header header;
  std::vector<VelodynePacket> packets;
};

/// nav_msgs/Odometry (pose in header.frame_id, twist in child_frame_id).
struct Odometry {
  Header header;
  std::string child_frame_id;
  Vector3 position;
  Quaternion orientation;
  std::array<double, 36> pose_covariance{};
  Vector3 linear;   ///< twist.twist.linear [m/s]
  Vector3 angular;  ///< twist.twist.angular [rad/s]
  std::array<double, 36> twist_covariance{};
};

/// sensor_msgs/Imu
struct Imu {
  Header header;
  Quaternion orientation;
  std::array<double, 9> orientation_covariance{};
  Vector3 angular_velocity;  ///< [rad/s]
  std::array<double, 9> angular_velocity_covariance{};
  Vector3 linear_acceleration;  ///< [m/s^2]
  std::array<double, 9> linear_acceleration_covariance{};
};

/// sensor_msgs/NavSatFix (status.status: -1 no fix, 0 fix, 1 SBAS, 2 GBAS; covariance ENU [m^2]).
struct NavSatFix {
  Header header;
  std::int8_t status = -1;
  std::uint16_t service = 1;
  double latitude = 0.0, longitude = 0.0, altitude = 0.0;
  std::array<double, 9> position_covariance{};
  std::uint8_t position_covariance_type = 0;  ///< 0 unknown, 1 approximated, 2 diagonal known, 3 known
};

/// geometry_msgs/TransformStamped: child frame -> header.frame_id.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Vector3 translation;
  Quaternion rotation;
};
/// tf2_msgs/TFMessage
struct TFMessage {
  std::vector<TransformStamped> transforms;
};

/// Decoders: throw perennial::InputError ("<type>: ...", e.g. "truncated at byte 812 of 640") on bytes
/// that do not hold the type. Encoders produce what the decoders read (and rosbag / Foxglove decode).
PointCloud2 decode_point_cloud2(std::span<const std::uint8_t> data, Serialization s);
VelodyneScan decode_velodyne_scan(std::span<const std::uint8_t> data, Serialization s);
Odometry decode_odometry(std::span<const std::uint8_t> data, Serialization s);
Imu decode_imu(std::span<const std::uint8_t> data, Serialization s);
NavSatFix decode_nav_sat_fix(std::span<const std::uint8_t> data, Serialization s);
TFMessage decode_tf_message(std::span<const std::uint8_t> data, Serialization s);

std::vector<std::uint8_t> encode(const PointCloud2& m, Serialization s);
std::vector<std::uint8_t> encode(const VelodyneScan& m, Serialization s);
std::vector<std::uint8_t> encode(const Odometry& m, Serialization s);
std::vector<std::uint8_t> encode(const Imu& m, Serialization s);
std::vector<std::uint8_t> encode(const NavSatFix& m, Serialization s);
std::vector<std::uint8_t> encode(const TFMessage& m, Serialization s);

/// Type names (ROS 1 spelling) of the structs above.
namespace types {
inline constexpr const char* kPointCloud2 = "sensor_msgs/PointCloud2";
inline constexpr const char* kVelodyneScan = "velodyne_msgs/VelodyneScan";
inline constexpr const char* kOdometry = "nav_msgs/Odometry";
inline constexpr const char* kImu = "sensor_msgs/Imu";
inline constexpr const char* kNavSatFix = "sensor_msgs/NavSatFix";
inline constexpr const char* kTFMessage = "tf2_msgs/TFMessage";
}  // namespace types

}  // namespace perennial::sensor::recording
