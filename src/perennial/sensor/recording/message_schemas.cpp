// The definitions of the message types perennial writes. The ROS 1 texts are the .msg files as rosbag stores
// them (Imu, Odometry, NavSatFix and their dependencies as in the connection headers of a real bag, trailing
// blanks removed); the ROS 2 texts hold the fields and constants only. ros_messages_test.cpp recomputes
// every MD5 from these texts.
#include "perennial/sensor/recording/message_schemas.hpp"

#include <array>
#include <initializer_list>

#include "perennial/sensor/recording/ros_messages.hpp"

namespace perennial::sensor::recording {
namespace {

// ---- ROS 1 .msg texts ----

constexpr std::string_view kImu1 =
    R"msg(# This is a message to hold data from an IMU (Inertial Measurement Unit)
#
# Accelerations should be in m/s^2 (not in g's), and rotational velocity should be in rad/sec
#
# If the covariance of the measurement is known, it should be filled in (if all you know is the
# variance of each measurement, e.g. from the datasheet, just put those along the diagonal)
# A covariance matrix of all zeros will be interpreted as "covariance unknown", and to use the
# data a covariance will have to be assumed or gotten from some other source
#
# If you have no estimate for one of the data elements (e.g. your IMU doesn't produce an orientation
# estimate), please set element 0 of the associated covariance matrix to -1
# If you are interpreting this message, please check for a value of -1 in the first element of each
# covariance matrix, and disregard the associated estimate.

Header header

geometry_msgs/Quaternion orientation
float64[9] orientation_covariance # Row major about x, y, z axes

geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance # Row major about x, y, z axes

geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance # Row major x, y z
)msg";

constexpr std::string_view kHeader1 = R"msg(# Standard metadata for higher-level stamped data types.
# This is generally used to communicate timestamped data
# in a particular coordinate frame.
#
# sequence ID: consecutively increasing ID
uint32 seq
#Two-integer timestamp that is expressed as:
# * stamp.sec: seconds (stamp_secs) since epoch (in Python the variable is called 'secs')
# * stamp.nsec: nanoseconds since stamp_secs (in Python the variable is called 'nsecs')
# time-handling sugar is provided by the client library
time stamp
#Frame this data is associated with
# 0: no frame
# 1: global frame
string frame_id
)msg";

constexpr std::string_view kQuaternion1 =
    R"msg(# This represents an orientation in free space in quaternion form.

float64 x
float64 y
float64 z
float64 w
)msg";

constexpr std::string_view kVector31 = R"msg(# This represents a vector in free space.

float64 x
float64 y
float64 z
)msg";

constexpr std::string_view kOdometry1 =
    R"msg(# This represents an estimate of a position and velocity in free space.
# The pose in this message should be specified in the coordinate frame given by header.frame_id.
# The twist in this message should be specified in the coordinate frame given by the child_frame_id
Header header
string child_frame_id
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist
)msg";

constexpr std::string_view kPoseWithCovariance1 =
    R"msg(# This represents a pose in free space with uncertainty.

Pose pose

# Row-major representation of the 6x6 covariance matrix
# The orientation parameters use a fixed-axis representation.
# In order, the parameters are:
# (x, y, z, rotation about X axis, rotation about Y axis, rotation about Z axis)
float64[36] covariance
)msg";

constexpr std::string_view kPose1 =
    R"msg(# A representation of pose in free space, composed of postion and orientation.
Point position
Quaternion orientation
)msg";

constexpr std::string_view kPoint1 = R"msg(# This contains the position of a point in free space
float64 x
float64 y
float64 z
)msg";

constexpr std::string_view kTwistWithCovariance1 =
    R"msg(# This expresses velocity in free space with uncertainty.

Twist twist

# Row-major representation of the 6x6 covariance matrix
# The orientation parameters use a fixed-axis representation.
# In order, the parameters are:
# (x, y, z, rotation about X axis, rotation about Y axis, rotation about Z axis)
float64[36] covariance
)msg";

constexpr std::string_view kTwist1 =
    R"msg(# This expresses velocity in free space broken into its linear and angular parts.
Vector3  linear
Vector3  angular
)msg";

constexpr std::string_view kNavSatFix1 =
    R"msg(# Navigation Satellite fix for any Global Navigation Satellite System
#
# Specified using the WGS 84 reference ellipsoid

# header.stamp specifies the ROS time for this measurement (the
#        corresponding satellite time may be reported using the
#        sensor_msgs/TimeReference message).
#
# header.frame_id is the frame of reference reported by the satellite
#        receiver, usually the location of the antenna.  This is a
#        Euclidean frame relative to the vehicle, not a reference
#        ellipsoid.
Header header

# satellite fix status information
NavSatStatus status

# Latitude [degrees]. Positive is north of equator; negative is south.
float64 latitude

# Longitude [degrees]. Positive is east of prime meridian; negative is west.
float64 longitude

# Altitude [m]. Positive is above the WGS 84 ellipsoid
# (quiet NaN if no altitude is available).
float64 altitude

# Position covariance [m^2] defined relative to a tangential plane
# through the reported position. The components are East, North, and
# Up (ENU), in row-major order.
#
# Beware: this coordinate system exhibits singularities at the poles.

float64[9] position_covariance

# If the covariance of the fix is known, fill it in completely. If the
# GPS receiver provides the variance of each measurement, put them
# along the diagonal. If only Dilution of Precision is available,
# estimate an approximate covariance from that.

uint8 COVARIANCE_TYPE_UNKNOWN = 0
uint8 COVARIANCE_TYPE_APPROXIMATED = 1
uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
uint8 COVARIANCE_TYPE_KNOWN = 3

uint8 position_covariance_type
)msg";

constexpr std::string_view kNavSatStatus1 =
    R"msg(# Navigation Satellite fix status for any Global Navigation Satellite System

# Whether to output an augmented fix is determined by both the fix
# type and the last time differential corrections were received.  A
# fix is valid when status >= STATUS_FIX.

int8 STATUS_NO_FIX =  -1        # unable to fix position
int8 STATUS_FIX =      0        # unaugmented fix
int8 STATUS_SBAS_FIX = 1        # with satellite-based augmentation
int8 STATUS_GBAS_FIX = 2        # with ground-based augmentation

int8 status

# Bits defining which Global Navigation Satellite System signals were
# used by the receiver.

uint16 SERVICE_GPS =     1
uint16 SERVICE_GLONASS = 2
uint16 SERVICE_COMPASS = 4      # includes BeiDou.
uint16 SERVICE_GALILEO = 8

uint16 service
)msg";

constexpr std::string_view kPointCloud21 =
    R"msg(# This message holds a collection of N-dimensional points, which may
# contain additional information such as normals, intensity, etc. The
# point data is stored as a binary blob, its layout described by the
# contents of the "fields" array.

# The point cloud data may be organized 2d (image-like) or 1d
# (unordered). Point clouds organized as 2d images may be produced by
# camera depth sensors such as stereo or time-of-flight.

# Time of sensor data acquisition, and the coordinate frame ID (for 3d
# points).
Header header

# 2D structure of the point cloud. If the cloud is unordered, height is
# 1 and width is the length of the point cloud.
uint32 height
uint32 width

# Describes the channels and their layout in the binary data blob.
PointField[] fields

bool    is_bigendian # Is this data bigendian?
uint32  point_step   # Length of a point in bytes
uint32  row_step     # Length of a row in bytes
uint8[] data         # Actual point data, size is (row_step*height)

bool is_dense        # True if there are no invalid points
)msg";

constexpr std::string_view kPointField1 = R"msg(# This message holds the description of one point entry in the
# PointCloud2 message format.
uint8 INT8    = 1
uint8 UINT8   = 2
uint8 INT16   = 3
uint8 UINT16  = 4
uint8 INT32   = 5
uint8 UINT32  = 6
uint8 FLOAT32 = 7
uint8 FLOAT64 = 8

string name      # Name of field
uint32 offset    # Offset from start of point struct
uint8  datatype  # Datatype enumeration, see above
uint32 count     # How many elements in the field
)msg";

constexpr std::string_view kVelodyneScan1 = R"msg(# Velodyne LIDAR scan packets.

Header           header         # standard ROS message header
VelodynePacket[] packets        # vector of raw packets
)msg";

constexpr std::string_view kVelodynePacket1 = R"msg(# Raw Velodyne LIDAR packet.

time stamp              # packet timestamp
uint8[1206] data        # packet contents
)msg";

constexpr std::string_view kTFMessage1 = R"msg(geometry_msgs/TransformStamped[] transforms
)msg";

constexpr std::string_view kTransformStamped1 =
    R"msg(# This expresses a transform from coordinate frame header.frame_id
# to the coordinate frame child_frame_id
#
# This message is mostly used by the
# <a href="http://wiki.ros.org/tf">tf</a> package.
# See its documentation for more information.

Header header
string child_frame_id # the frame id of the child frame
Transform transform
)msg";

constexpr std::string_view kTransform1 =
    R"msg(# This represents the transform between two coordinate frames in free space.

Vector3 translation
Quaternion rotation
)msg";

// ---- ROS 2 .msg texts (types fully qualified, so that any ros2msg parser resolves them) ----

constexpr std::string_view kTime2 = "int32 sec\nuint32 nanosec\n";
constexpr std::string_view kHeader2 = "builtin_interfaces/Time stamp\nstring frame_id\n";
constexpr std::string_view kPointCloud22 = R"msg(std_msgs/Header header
uint32 height
uint32 width
sensor_msgs/PointField[] fields
bool is_bigendian
uint32 point_step
uint32 row_step
uint8[] data
bool is_dense
)msg";
constexpr std::string_view kPointField2 = R"msg(uint8 INT8 = 1
uint8 UINT8 = 2
uint8 INT16 = 3
uint8 UINT16 = 4
uint8 INT32 = 5
uint8 UINT32 = 6
uint8 FLOAT32 = 7
uint8 FLOAT64 = 8
string name
uint32 offset
uint8 datatype
uint32 count
)msg";
constexpr std::string_view kVelodyneScan2 =
    "std_msgs/Header header\nvelodyne_msgs/VelodynePacket[] packets\n";
constexpr std::string_view kVelodynePacket2 = "builtin_interfaces/Time stamp\nuint8[1206] data\n";
constexpr std::string_view kOdometry2 = R"msg(std_msgs/Header header
string child_frame_id
geometry_msgs/PoseWithCovariance pose
geometry_msgs/TwistWithCovariance twist
)msg";
constexpr std::string_view kPoseWithCovariance2 = "geometry_msgs/Pose pose\nfloat64[36] covariance\n";
constexpr std::string_view kPose2 = "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n";
constexpr std::string_view kPoint2 = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kQuaternion2 = "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
constexpr std::string_view kTwistWithCovariance2 = "geometry_msgs/Twist twist\nfloat64[36] covariance\n";
constexpr std::string_view kTwist2 = "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n";
constexpr std::string_view kVector32 = "float64 x\nfloat64 y\nfloat64 z\n";
constexpr std::string_view kImu2 = R"msg(std_msgs/Header header
geometry_msgs/Quaternion orientation
float64[9] orientation_covariance
geometry_msgs/Vector3 angular_velocity
float64[9] angular_velocity_covariance
geometry_msgs/Vector3 linear_acceleration
float64[9] linear_acceleration_covariance
)msg";
constexpr std::string_view kNavSatFix2 = R"msg(std_msgs/Header header
sensor_msgs/NavSatStatus status
float64 latitude
float64 longitude
float64 altitude
float64[9] position_covariance
uint8 COVARIANCE_TYPE_UNKNOWN = 0
uint8 COVARIANCE_TYPE_APPROXIMATED = 1
uint8 COVARIANCE_TYPE_DIAGONAL_KNOWN = 2
uint8 COVARIANCE_TYPE_KNOWN = 3
uint8 position_covariance_type
)msg";
constexpr std::string_view kNavSatStatus2 = R"msg(int8 STATUS_NO_FIX = -1
int8 STATUS_FIX = 0
int8 STATUS_SBAS_FIX = 1
int8 STATUS_GBAS_FIX = 2
int8 status
uint16 SERVICE_GPS = 1
uint16 SERVICE_GLONASS = 2
uint16 SERVICE_COMPASS = 4
uint16 SERVICE_GALILEO = 8
uint16 service
)msg";
constexpr std::string_view kTFMessage2 = "geometry_msgs/TransformStamped[] transforms\n";
constexpr std::string_view kTransformStamped2 =
    "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n";
constexpr std::string_view kTransform2 =
    "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n";

struct Section {
  std::string_view type;
  std::string_view text;
};

// The gendeps --cat layout (rosbag2's MCAP writer uses the same): the root text, then for each dependency a
// line of 80 '=' and "MSG: pkg/Type" before its text, sections separated by a newline. The ROS 1 order is
// gendeps' (depth first, fields in order), the ROS 2 one rosbag2's (depth first, dependencies by name).
std::string full_text(std::string_view root, std::initializer_list<Section> deps) {
  std::string out(root);
  for (const Section& d : deps) {
    out += '\n';
    out.append(80, '=');
    out += "\nMSG: ";
    out += d.type;
    out += '\n';
    out += d.text;
  }
  return out;
}

const std::array<MessageSchema, 6>& schemas() {
  constexpr Section kHeader1S{"std_msgs/Header", kHeader1}, kHeader2S{"std_msgs/Header", kHeader2};
  constexpr Section kTime2S{"builtin_interfaces/Time", kTime2};
  constexpr Section kQuaternion1S{"geometry_msgs/Quaternion", kQuaternion1},
      kQuaternion2S{"geometry_msgs/Quaternion", kQuaternion2};
  constexpr Section kVector31S{"geometry_msgs/Vector3", kVector31},
      kVector32S{"geometry_msgs/Vector3", kVector32};

  // Function statics: built once (thread-safe), the views below point into them for the program's life.
  static const std::array<std::string, 6> ros1 = {
      full_text(kPointCloud21, {kHeader1S, {"sensor_msgs/PointField", kPointField1}}),
      full_text(kVelodyneScan1, {kHeader1S, {"velodyne_msgs/VelodynePacket", kVelodynePacket1}}),
      full_text(kOdometry1, {kHeader1S,
                             {"geometry_msgs/PoseWithCovariance", kPoseWithCovariance1},
                             {"geometry_msgs/Pose", kPose1},
                             {"geometry_msgs/Point", kPoint1},
                             kQuaternion1S,
                             {"geometry_msgs/TwistWithCovariance", kTwistWithCovariance1},
                             {"geometry_msgs/Twist", kTwist1},
                             kVector31S}),
      full_text(kImu1, {kHeader1S, kQuaternion1S, kVector31S}),
      full_text(kNavSatFix1, {kHeader1S, {"sensor_msgs/NavSatStatus", kNavSatStatus1}}),
      full_text(kTFMessage1, {{"geometry_msgs/TransformStamped", kTransformStamped1},
                              kHeader1S,
                              {"geometry_msgs/Transform", kTransform1},
                              kVector31S,
                              kQuaternion1S}),
  };
  static const std::array<std::string, 6> ros2 = {
      full_text(kPointCloud22, {{"sensor_msgs/PointField", kPointField2}, kHeader2S, kTime2S}),
      full_text(kVelodyneScan2, {kHeader2S, kTime2S, {"velodyne_msgs/VelodynePacket", kVelodynePacket2}}),
      full_text(kOdometry2, {{"geometry_msgs/PoseWithCovariance", kPoseWithCovariance2},
                             {"geometry_msgs/Pose", kPose2},
                             {"geometry_msgs/Point", kPoint2},
                             kQuaternion2S,
                             {"geometry_msgs/TwistWithCovariance", kTwistWithCovariance2},
                             {"geometry_msgs/Twist", kTwist2},
                             kVector32S,
                             kHeader2S,
                             kTime2S}),
      full_text(kImu2, {kQuaternion2S, kVector32S, kHeader2S, kTime2S}),
      full_text(kNavSatFix2, {{"sensor_msgs/NavSatStatus", kNavSatStatus2}, kHeader2S, kTime2S}),
      full_text(kTFMessage2, {{"geometry_msgs/TransformStamped", kTransformStamped2},
                              {"geometry_msgs/Transform", kTransform2},
                              kQuaternion2S,
                              kVector32S,
                              kHeader2S,
                              kTime2S}),
  };
  static const std::array<MessageSchema, 6> table = {{
      {types::kPointCloud2, "sensor_msgs/msg/PointCloud2", "1158d486dd51d683ce2f1be655c3c181", ros1[0],
       ros2[0]},
      {types::kVelodyneScan, "velodyne_msgs/msg/VelodyneScan", "50804fc9533a0e579e6322c04ae70566", ros1[1],
       ros2[1]},
      {types::kOdometry, "nav_msgs/msg/Odometry", "cd5e73d190d741a2f92e81eda573aca7", ros1[2], ros2[2]},
      {types::kImu, "sensor_msgs/msg/Imu", "6a62c6daae103f4ff57a132d6f95cec2", ros1[3], ros2[3]},
      {types::kNavSatFix, "sensor_msgs/msg/NavSatFix", "2d3a8cd499b9b4a0249fb98fd05cfa48", ros1[4], ros2[4]},
      {types::kTFMessage, "tf2_msgs/msg/TFMessage", "94810edda583a504dfda3829e70d7eec", ros1[5], ros2[5]},
  }};
  return table;
}

}  // namespace

const MessageSchema* find_message_schema(std::string_view type) {
  for (const MessageSchema& s : schemas()) {
    if (type == s.type || type == s.ros2_type) return &s;
  }
  return nullptr;
}

std::string ros1_type_name(std::string_view type) {
  // Only the interface kind "msg" is dropped: "pkg/srv/Type" is no message type and stays as given.
  constexpr std::string_view kMsg = "/msg/";
  const auto slash = type.find('/');
  if (slash != std::string_view::npos && type.substr(slash, kMsg.size()) == kMsg) {
    return std::string(type.substr(0, slash)) + "/" + std::string(type.substr(slash + kMsg.size()));
  }
  return std::string(type);
}

}  // namespace perennial::sensor::recording
