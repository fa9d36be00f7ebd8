#pragma once
// ROS 1 bags (format 2.0): read with Debian's librosbag_storage (bz2 and lz4 chunks, no ROS master),
// written by perennial itself (uncompressed chunks, connection and chunk indexes) so rosbag reads them.
#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "perennial/sensor/recording/message_log.hpp"

namespace perennial::sensor::recording {

std::unique_ptr<MessageLog> open_ros1_bag(const std::filesystem::path& bag);
/// (topic, type, md5) of each connection as librosbag reads them (for tests of the writer).
std::vector<std::array<std::string, 3>> ros1_bag_connections(const std::filesystem::path& bag);

/// Creates (replaces) `bag`; messages are ROS 1 serialized.
std::unique_ptr<MessageLogWriter> create_ros1_bag(const std::filesystem::path& bag);

}  // namespace perennial::sensor::recording
