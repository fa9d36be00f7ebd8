#pragma once
// The definitions of the message types perennial writes, as a recording stores them so that other tools
// (rosbag, Foxglove, ros2 bag) can decode the messages: the ROS 1 full text with its dependencies and its
// MD5 (bag connection headers), the ROS 2 `ros2msg` text (MCAP schemas, rosbag2 type descriptions).
#include <string>
#include <string_view>

namespace perennial::sensor::recording {

struct MessageSchema {
  std::string_view type;             ///< ROS 1 spelling, "sensor_msgs/PointCloud2"
  std::string_view ros2_type;        ///< "sensor_msgs/msg/PointCloud2"
  std::string_view md5;              ///< ROS 1 MD5 sum of the definition
  std::string_view ros1_definition;  ///< gendeps --cat text: the type, then "===...\nMSG: dep" sections
  std::string_view ros2_definition;  ///< ros2msg text, same layout, ROS 2 field sets (Header without seq)
};

/// The schema of `type` (either spelling), nullptr for a type perennial does not know.
const MessageSchema* find_message_schema(std::string_view type);

/// "pkg/msg/Type" -> "pkg/Type"; a ROS 1 spelling is returned as it is.
std::string ros1_type_name(std::string_view type);

}  // namespace perennial::sensor::recording
