// ROS 1 bags read with Debian's librosbag_storage: it handles bz2/lz4 chunks and the index, we only copy
// each message's serialized bytes out. The only file that includes the rosbag headers.
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <string_view>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/ros1_bag.hpp"

namespace perennial::sensor::recording {
namespace {

// librosbag reports through console_bridge, which prints to stderr: its warnings (e.g. messages it skips)
// and errors (before the exception that also reaches us) go to perennial's log instead.
class ConsoleToSpdlog final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*file*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN)
      spdlog::warn("librosbag: {}", text);
    else
      spdlog::debug("librosbag: {}", text);
  }
};

void route_librosbag_messages() {
  static ConsoleToSpdlog handler;
  static const bool installed = (console_bridge::useOutputHandler(&handler), true);
  (void)installed;
}

// Says what the first bytes of a file that is not a bag are: text as it is, anything else in hex.
std::string describe_start(std::string_view head) {
  if (head.empty()) return "the file is empty";
  const bool text = std::all_of(head.begin(), head.end(),
                                [](char c) { return std::isprint(static_cast<unsigned char>(c)) != 0; });
  if (text) return fmt::format("it starts with \"{}\"", head);
  std::string hex;
  for (const char c : head)
    hex += fmt::format("{}{:02x}", hex.empty() ? "" : " ", static_cast<unsigned char>(c));
  return fmt::format("it starts with bytes {}", hex);
}

// Before librosbag sees the file, so that a missing file or another format gets a one-line message.
void check_magic(const std::filesystem::path& bag) {
  std::error_code ignored;
  if (std::filesystem::is_directory(bag, ignored))
    throw InputError(fmt::format("{}: a folder, not a ROS 1 bag file", bag.string()));
  std::ifstream in(bag, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open: {}", bag.string(), std::strerror(errno)));
  std::array<char, 16> head{};
  in.read(head.data(), head.size());
  const std::string_view start(head.data(), static_cast<std::size_t>(in.gcount()));
  // "#ROSBAG V2.0" and the older "#ROSRECORD V1.2": librosbag reads both and rejects other versions.
  if (start.starts_with("#ROSBAG V") || start.starts_with("#ROSRECORD V")) return;
  throw InputError(
      fmt::format("{}: not a ROS 1 bag (no '#ROSBAG V2.0' magic; {})", bag.string(), describe_start(start)));
}

// librosbag throws rosbag::BagException (and std::bad_alloc or boost errors on garbage lengths).
[[noreturn]] void rethrow_as_input_error(const std::filesystem::path& bag, const std::exception& e) {
  if (dynamic_cast<const rosbag::BagUnindexedException*>(&e) != nullptr)
    throw InputError(fmt::format(
        "{}: the ROS 1 bag has no index (recording interrupted? `rosbag reindex` repairs it)", bag.string()));
  // librosbag's short reads ("Error reading from file: wanted 4 bytes, read 0 bytes") mean it met the end.
  const std::string_view what = e.what();
  if (dynamic_cast<const rosbag::BagIOException*>(&e) != nullptr &&
      what.starts_with("Error reading from file")) {
    std::error_code ignored;
    throw InputError(fmt::format("{}: truncated ROS 1 bag ({} bytes; librosbag: {})", bag.string(),
                                 std::filesystem::file_size(bag, ignored), what));
  }
  throw InputError(fmt::format("{}: cannot read the ROS 1 bag: {}", bag.string(), what));
}

class Ros1BagReader final : public MessageLog {
 public:
  explicit Ros1BagReader(const std::filesystem::path& bag) : path_(bag) {
    check_magic(bag);
    route_librosbag_messages();
    try {
      bag_.open(bag.string(), rosbag::bagmode::Read);
      collect_topics();
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& e) {
      rethrow_as_input_error(path_, e);
    }
  }
  Ros1BagReader(const Ros1BagReader&) = delete;  // topic_by_name_ points into topics_
  Ros1BagReader& operator=(const Ros1BagReader&) = delete;

  [[nodiscard]] std::string format() const override { return "ROS 1 bag"; }
  [[nodiscard]] const std::filesystem::path& path() const override { return path_; }
  [[nodiscard]] const std::vector<TopicInfo>& topics() const override { return topics_; }

  void read(const std::vector<std::string>& topics,
            const std::function<void(const Message&)>& on_message) const override {
    // An exception from the callback is the caller's: it must pass through unchanged, not as a bag error.
    std::exception_ptr from_callback;
    try {
      rosbag::View view =
          topics.empty() ? rosbag::View(bag_) : rosbag::View(bag_, rosbag::TopicQuery(topics));
      std::vector<std::uint8_t>
          buffer;  // one buffer for all messages: the span is valid during the callback only
      for (const rosbag::MessageInstance& instance : view) {
        const std::uint32_t size = instance.size();
        if (buffer.size() < size) buffer.resize(size);
        ros::serialization::OStream stream(buffer.data(), size);
        instance.write(stream);
        const Message message{topic_by_name_.at(instance.getTopic()), instance.getTime().toSec(),
                              std::span<const std::uint8_t>(buffer.data(), size)};
        try {
          on_message(message);
        } catch (...) {
          from_callback = std::current_exception();
          break;
        }
      }
    } catch (const std::exception& e) {
      rethrow_as_input_error(path_, e);
    }
    if (from_callback) std::rethrow_exception(from_callback);
  }

  // (topic, type, md5) of every connection, as librosbag read them.
  [[nodiscard]] const std::vector<std::array<std::string, 3>>& connections() const { return connections_; }

 private:
  void collect_topics() {
    // A query sees every connection, also those without messages (which the view itself leaves out).
    std::map<std::string, TopicInfo> by_name;
    const auto visit = [&](const rosbag::ConnectionInfo* c) {
      connections_.push_back({c->topic, c->datatype, c->md5sum});
      auto [it, added] =
          by_name.try_emplace(c->topic, TopicInfo{c->topic, c->datatype, Serialization::kRos1});
      // Decoding goes by the topic's type: two types on one topic would be decoded wrongly.
      if (!added && it->second.type != c->datatype)
        throw InputError(fmt::format("{}: topic {} has connections of two types, {} and {}", path_.string(),
                                     c->topic, it->second.type, c->datatype));
      return true;
    };
    rosbag::View view(bag_, visit);
    for (const rosbag::MessageInstance& instance : view) {  // reads the index only, no message data
      TopicInfo& topic = by_name.at(instance.getTopic());
      const double stamp = instance.getTime().toSec();
      if (topic.count == 0 || stamp < topic.first_stamp) topic.first_stamp = stamp;
      if (topic.count == 0 || stamp > topic.last_stamp) topic.last_stamp = stamp;
      ++topic.count;
    }
    topics_.reserve(by_name.size());
    for (auto& [name, topic] : by_name) topics_.push_back(std::move(topic));
    for (const TopicInfo& topic : topics_) topic_by_name_.emplace(topic.name, &topic);
    std::sort(connections_.begin(), connections_.end());
  }

  std::filesystem::path path_;
  rosbag::Bag bag_;
  std::vector<TopicInfo> topics_;                          // sorted by name (from the map)
  std::map<std::string, const TopicInfo*> topic_by_name_;  // into topics_, which no longer changes
  std::vector<std::array<std::string, 3>> connections_;
};

}  // namespace

std::unique_ptr<MessageLog> open_ros1_bag(const std::filesystem::path& bag) {
  return std::make_unique<Ros1BagReader>(bag);
}

// Not in ros1_bag.hpp yet: the tests declare it themselves to check what librosbag reads from our bags.
std::vector<std::array<std::string, 3>> ros1_bag_connections(const std::filesystem::path& bag) {
  return Ros1BagReader(bag).connections();
}

}  // namespace perennial::sensor::recording
