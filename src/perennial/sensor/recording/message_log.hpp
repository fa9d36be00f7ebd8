#pragma once
// A recording of serialized messages, whatever its container: a ROS 1 bag, a rosbag2 sqlite3 file or an
// MCAP file. The containers only move bytes; ros_messages.hpp decodes the few message types perennial
// uses, in either serialization (ROS 1 or CDR). recorded_drive.hpp turns the streams into a drive.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace perennial::sensor::recording {

/// How the messages of a topic are serialized.
enum class Serialization : std::uint8_t {
  kRos1,  ///< ROS 1: little-endian, uint32 length-prefixed strings and arrays, no alignment
  kCdr,   ///< ROS 2: OMG CDR with a 4-byte encapsulation header (little- or big-endian), aligned
};

/// One topic of a recording, as `rosbag info` / `ros2 bag info` lists it.
struct TopicInfo {
  std::string name;  ///< e.g. "/velodyne_packets"
  std::string type;  ///< ROS 1 spelling, "sensor_msgs/PointCloud2" (a ROS 2 "pkg/msg/Type" loses "msg/")
  Serialization serialization = Serialization::kRos1;
  std::size_t count = 0;     ///< messages on the topic
  double first_stamp = 0.0;  ///< record (receive) time of the first message [s, UNIX]; 0 when count is 0
  double last_stamp = 0.0;
};

/// One message as stored: its topic, its record time and its serialized bytes (valid during the callback).
struct Message {
  const TopicInfo* topic = nullptr;
  double stamp = 0.0;  ///< record (receive) time [s, UNIX]; the message's own header stamp is inside `data`
  std::span<const std::uint8_t> data;
};

/// A recording open for reading. Throws perennial::InputError naming the file (and the record, offset or
/// row) on anything malformed.
class MessageLog {
 public:
  virtual ~MessageLog() = default;
  /// "ROS 1 bag", "rosbag2 sqlite3", "MCAP".
  [[nodiscard]] virtual std::string format() const = 0;
  [[nodiscard]] virtual const std::filesystem::path& path() const = 0;
  /// Every topic, sorted by name.
  [[nodiscard]] virtual const std::vector<TopicInfo>& topics() const = 0;
  /// Calls `on_message` for each message of the named topics (all topics when `topics` is empty) in
  /// record-time order (ties in storage order).
  virtual void read(const std::vector<std::string>& topics,
                    const std::function<void(const Message&)>& on_message) const = 0;
};

/// Opens a ROS 1 bag (`.bag`), a rosbag2 folder (holding `metadata.yaml`) or file (`.db3`), or an MCAP
/// file (`.mcap`), recognised from the path; InputError for anything else, saying what was found.
std::unique_ptr<MessageLog> open_message_log(const std::filesystem::path& path);

/// A topic to write: its name, its type (ROS 1 spelling) and the serialization of the bytes given.
struct TopicToWrite {
  std::string name;
  std::string type;
};

/// Writes a recording topic by topic; the file is complete (index, summary) once close() returns (or the
/// writer is destroyed). Messages must come in record-time order.
class MessageLogWriter {
 public:
  virtual ~MessageLogWriter() = default;
  /// Declares a topic; returns its id for write(). The type must be one ros_messages.hpp knows (its
  /// definition and MD5 go into the file so rosbag / Foxglove can decode it).
  virtual std::size_t add_topic(const TopicToWrite& topic) = 0;
  /// Appends one message of topic `id`, serialized as this writer's serialization() says.
  virtual void write(std::size_t id, double stamp, std::span<const std::uint8_t> data) = 0;
  virtual void close() = 0;
  [[nodiscard]] virtual Serialization serialization() const = 0;
};

}  // namespace perennial::sensor::recording
