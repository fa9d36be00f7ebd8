// Which topics of a message recording a drive is read from: by message type, the options choosing where
// a recording has several of a kind.
#include <fmt/format.h>

#include <algorithm>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"
#include "perennial/sensor/recording/ros_messages.hpp"

namespace perennial::sensor::recording {
namespace {

std::string list_topics(const std::vector<TopicInfo>& topics) {
  std::string s;
  for (const TopicInfo& t : topics)
    s += fmt::format("{}{} ({}, {})", s.empty() ? "" : ", ", t.name, t.type, t.count);
  return s.empty() ? "none" : s;
}

/// A ground-truth pose stream of a simulator (Gazebo's /ground_truth/state, perennial's /ground_truth):
/// an Odometry that is not the wheel odometry.
bool truth_topic(const std::string& name) {
  return name.find("ground_truth") != std::string::npos || name.find("groundtruth") != std::string::npos ||
         name.find("true_pose") != std::string::npos || name == kLocalOriginTopic;
}

/// The one topic of `types` (with `named`, that one); "" when there is none and it is not `required`.
std::string pick(const std::vector<TopicInfo>& topics, const std::vector<std::string>& types,
                 const std::string& named, const char* what, const char* option, bool want_truth,
                 const std::string& where) {
  const auto fits = [&](const TopicInfo& t) {
    return std::find(types.begin(), types.end(), t.type) != types.end() &&
           (want_truth ? truth_topic(t.name) : !truth_topic(t.name));
  };
  if (!named.empty()) {
    const auto it =
        std::find_if(topics.begin(), topics.end(), [&](const TopicInfo& t) { return t.name == named; });
    if (it == topics.end())
      throw InputError(fmt::format("{}: {} {}: no such topic; the recording has: {}", where, option, named,
                                   list_topics(topics)));
    if (std::find(types.begin(), types.end(), it->type) == types.end())
      throw InputError(fmt::format("{}: {} {}: a {} is not a {} stream ({})", where, option, named, it->type,
                                   what, fmt::join(types, " or ")));
    return named;
  }
  std::vector<std::string> found;
  for (const TopicInfo& t : topics)
    if (fits(t)) found.push_back(t.name);
  if (found.size() > 1)
    throw InputError(fmt::format("{}: {} {} topics ({}): choose one with {}; the recording has: {}", where,
                                 found.size(), what, fmt::join(found, ", "), option, list_topics(topics)));
  return found.empty() ? std::string() : found.front();
}

}  // namespace

StreamChoice select_streams(const std::vector<TopicInfo>& topics, const RecordingOptions& options,
                            const std::string& where) {
  StreamChoice c;
  // Raw packets before point clouds: a driver that records both made its clouds from the same packets.
  if (options.lidar_topic.empty())
    c.lidar = pick(topics, {types::kVelodyneScan}, "", "LiDAR", "--lidar-topic", false, where);
  if (c.lidar.empty())
    c.lidar = pick(topics, {types::kVelodyneScan, types::kPointCloud2}, options.lidar_topic, "LiDAR",
                   "--lidar-topic", false, where);
  for (const TopicInfo& t : topics)
    if (t.name == c.lidar) c.lidar_type = t.type;
  c.odometry = pick(topics, {types::kOdometry}, options.odom_topic, "odometry", "--odom-topic", false, where);
  c.imu = pick(topics, {types::kImu}, options.imu_topic, "IMU", "--imu-topic", false, where);
  c.gnss = pick(topics, {types::kNavSatFix}, options.gnss_topic, "GNSS", "--gnss-topic", false, where);
  c.truth = pick(topics, {types::kOdometry}, "", "ground-truth", "", true, where);
  if (c.truth == kLocalOriginTopic) c.truth.clear();
  for (const TopicInfo& t : topics) {
    if (t.name == "/tf_static" && t.type == types::kTFMessage) c.tf_static = t.name;
    if (t.name == kLocalOriginTopic && t.type == types::kNavSatFix) c.origin = t.name;
  }
  if (c.odometry.empty())
    throw InputError(
        fmt::format("{}: no wheel odometry (a nav_msgs/Odometry topic): cannot predict; the recording "
                    "has: {}",
                    where, list_topics(topics)));
  return c;
}

}  // namespace perennial::sensor::recording
