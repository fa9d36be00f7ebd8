// ROS 1 bags (format 2.0, http://wiki.ros.org/Bags/Format/2.0) written by perennial itself: uncompressed
// chunks of about 768 KiB holding connection and message records, each chunk followed by its index, and
// at the end the connection and chunk info records that rosbag reads first. The layout follows what
// `rosbag record` writes, so rosbag, rqt_bag and Foxglove open the files.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <string>
#include <string_view>
#include <utility>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"
#include "perennial/sensor/recording/ros1_bag.hpp"

namespace perennial::sensor::recording {
namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
// rosbag pads the bag header record (header + data) to 4096 bytes so it can be rewritten in place.
constexpr std::size_t kBagHeaderRecordSize = 4096;
constexpr std::size_t kChunkSize = 768 * 1024;  // rosbag's default chunk threshold
// Keeps every record length (and a chunk holding one big message) within the format's uint32.
constexpr std::size_t kMaxMessageSize = std::size_t{1} << 31;

enum Op : char {
  kMessageData = 0x02,
  kBagHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

struct BagTime {
  std::uint32_t sec = 0;
  std::uint32_t nsec = 0;
  auto operator<=>(const BagTime&) const = default;
};

// Integers are little-endian in every record.
template <class T>
std::string le(T value) {
  std::string bytes(sizeof(T), '\0');
  for (std::size_t i = 0; i < sizeof(T); ++i) bytes[i] = static_cast<char>((value >> (8 * i)) & 0xFF);
  return bytes;
}
std::string le(BagTime t) { return le(t.sec) + le(t.nsec); }
std::string le_size(std::size_t n) { return le(static_cast<std::uint32_t>(n)); }

// A header field: its length, then "name=value" (the value is binary for integers and times).
std::string field(std::string_view name, std::string_view value) {
  std::string f = le_size(name.size() + 1 + value.size());
  f.append(name).append(1, '=').append(value);
  return f;
}
std::string op_field(Op op) { return field("op", std::string_view(reinterpret_cast<const char*>(&op), 1)); }

// A record: header length, header, data length, data.
void append_record(std::string& out, std::string_view header, std::string_view data) {
  out.append(le_size(header.size())).append(header).append(le_size(data.size())).append(data);
}
std::string record(std::string_view header, std::string_view data) {
  std::string r;
  append_record(r, header, data);
  return r;
}

class Ros1BagWriter final : public MessageLogWriter {
 public:
  explicit Ros1BagWriter(const std::filesystem::path& bag) : bag_(bag), tmp_(bag.string() + ".tmp") {
    file_ = std::fopen(tmp_.c_str(), "wb");
    if (file_ == nullptr)
      throw InputError(
          fmt::format("{}: cannot create {}: {}", bag_.string(), tmp_.string(), std::strerror(errno)));
    try {
      put(kMagic);
      put(bag_header(0));  // index_pos 0 marks the bag unindexed until close() rewrites this record
    } catch (...) {
      discard();
      throw;
    }
  }

  ~Ros1BagWriter() override {
    // Destroyed while an exception unwinds: the recording is cut short, do not publish it as complete.
    if (std::uncaught_exceptions() > uncaught_at_start_) {
      discard();
      return;
    }
    try {
      close();
    } catch (...) {  // a destructor must not throw; close() explicitly to see errors
    }
  }

  Ros1BagWriter(const Ros1BagWriter&) = delete;
  Ros1BagWriter& operator=(const Ros1BagWriter&) = delete;

  std::size_t add_topic(const TopicToWrite& topic) override {
    check_open("add_topic");
    for (const Connection& c : connections_)
      if (c.topic == topic.name)
        throw OptionsError(fmt::format("{}: topic {} added twice", bag_.string(), topic.name));
    const MessageSchema* schema = find_message_schema(topic.type);
    if (schema == nullptr)
      throw OptionsError(fmt::format("{}: topic {}: perennial has no message definition for type {}",
                                     bag_.string(), topic.name, topic.type));
    const std::size_t id = connections_.size();
    const std::string header =
        op_field(kConnection) + field("topic", topic.name) + field("conn", le_size(id));
    // The connection header a ROS 1 publisher sends; rosbag keeps it as the record's data.
    const std::string data = field("topic", topic.name) + field("type", schema->type) +
                             field("md5sum", schema->md5) +
                             field("message_definition", schema->ros1_definition) +
                             field("callerid", "/perennial") + field("latching", "0");
    connections_.push_back({topic.name, record(header, data), false});
    return id;
  }

  void write(std::size_t id, double stamp, std::span<const std::uint8_t> data) override {
    check_open("write");
    if (id >= connections_.size())
      throw OptionsError(fmt::format("{}: no topic with id {}", bag_.string(), id));
    const BagTime time = bag_time(stamp);
    if (data.size() > kMaxMessageSize)
      throw InputError(
          fmt::format("{}: message of {} bytes at {:.9f} s: more than the 2 GiB perennial writes",
                      bag_.string(), data.size(), stamp));
    if (chunk_.empty()) chunk_start_ = chunk_end_ = time;
    chunk_start_ = std::min(chunk_start_, time);
    chunk_end_ = std::max(chunk_end_, time);
    Connection& connection = connections_[id];
    // As rosbag does: the connection record also goes into the first chunk using it (`rosbag reindex`).
    if (!connection.in_chunk) {
      chunk_ += connection.record;
      connection.in_chunk = true;
    }
    const auto conn = static_cast<std::uint32_t>(id);
    chunk_index_[conn].push_back({time, static_cast<std::uint32_t>(chunk_.size())});
    const std::string header = op_field(kMessageData) + field("conn", le(conn)) + field("time", le(time));
    append_record(chunk_, header, std::string_view(reinterpret_cast<const char*>(data.data()), data.size()));
    if (chunk_.size() >= kChunkSize) flush_chunk();
  }

  void close() override {
    if (file_ == nullptr) return;
    if (failed_) {
      discard();
      throw InputError(fmt::format("{}: not written: an earlier write failed", bag_.string()));
    }
    try {
      if (!chunk_.empty()) flush_chunk();
      const std::uint64_t index_pos = pos_;
      for (const Connection& c : connections_) put(c.record);
      for (const ChunkInfo& chunk : chunks_) put(chunk_info_record(chunk));
      if (std::fseek(file_, static_cast<long>(kMagic.size()), SEEK_SET) != 0) fail("cannot seek");
      put(bag_header(index_pos));
      // Flushed to the disk before the rename, so the final name never holds a partial bag.
      if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) fail("cannot write");
      std::FILE* file = std::exchange(file_, nullptr);
      if (std::fclose(file) != 0) fail("cannot write");
      std::error_code error;
      std::filesystem::rename(tmp_, bag_, error);
      if (error)
        throw InputError(
            fmt::format("{}: cannot rename {} to it: {}", bag_.string(), tmp_.string(), error.message()));
    } catch (...) {
      discard();
      throw;
    }
  }

  [[nodiscard]] Serialization serialization() const override { return Serialization::kRos1; }

 private:
  struct Connection {
    std::string topic;
    std::string record;  // written in the first chunk using it and again in the index section
    bool in_chunk = false;
  };
  struct IndexEntry {
    BagTime time;
    std::uint32_t offset;  // of the message record in the uncompressed chunk data
  };
  struct ChunkInfo {
    std::uint64_t pos = 0;  // of the chunk record in the file
    BagTime start, end;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> counts;  // connection, messages
  };

  void check_open(std::string_view what) const {
    if (file_ == nullptr || failed_)
      throw OptionsError(fmt::format("{}: {} after close() or after a failed write", bag_.string(), what));
  }

  // ROS 1 time is uint32 seconds and nanoseconds; rosbag skips messages at time 0 (below ros::TIME_MIN).
  [[nodiscard]] BagTime bag_time(double stamp) const {
    constexpr double kLimit = 4294967296.0;
    const double ns = std::round(stamp * 1e9);
    if (!(ns >= 1.0 && ns < kLimit * 1e9))
      throw InputError(fmt::format("{}: record time {} s is outside the ROS 1 bag range [1 ns, 2^32 s)",
                                   bag_.string(), stamp));
    const auto total = static_cast<std::uint64_t>(ns);
    return {static_cast<std::uint32_t>(total / 1'000'000'000),
            static_cast<std::uint32_t>(total % 1'000'000'000)};
  }

  [[nodiscard]] std::string bag_header(std::uint64_t index_pos) const {
    const std::string header = op_field(kBagHeader) + field("index_pos", le(index_pos)) +
                               field("conn_count", le_size(connections_.size())) +
                               field("chunk_count", le_size(chunks_.size()));
    return record(header, std::string(kBagHeaderRecordSize - header.size(), ' '));
  }

  [[nodiscard]] static std::string chunk_info_record(const ChunkInfo& chunk) {
    const std::string header = op_field(kChunkInfo) + field("ver", le(std::uint32_t{1})) +
                               field("chunk_pos", le(chunk.pos)) + field("start_time", le(chunk.start)) +
                               field("end_time", le(chunk.end)) +
                               field("count", le_size(chunk.counts.size()));
    std::string data;
    for (const auto& [conn, count] : chunk.counts) data += le(conn) + le(count);
    return record(header, data);
  }

  // The open chunk, then one index data record per connection in it.
  void flush_chunk() {
    ChunkInfo info{pos_, chunk_start_, chunk_end_, {}};
    const std::string header =
        op_field(kChunk) + field("compression", "none") + field("size", le_size(chunk_.size()));
    put(le_size(header.size()) + header + le_size(chunk_.size()));
    put(chunk_);
    for (const auto& [conn, entries] : chunk_index_) {
      const std::string index_header = op_field(kIndexData) + field("ver", le(std::uint32_t{1})) +
                                       field("conn", le(conn)) + field("count", le_size(entries.size()));
      std::string data;
      data.reserve(entries.size() * 12);
      for (const IndexEntry& e : entries) data += le(e.time) + le(e.offset);
      put(record(index_header, data));
      info.counts.emplace_back(conn, static_cast<std::uint32_t>(entries.size()));
    }
    chunks_.push_back(std::move(info));
    chunk_.clear();  // keeps its capacity for the next chunk
    chunk_index_.clear();
  }

  void put(std::string_view bytes) {
    if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("cannot write");
    pos_ += bytes.size();
  }

  [[noreturn]] void fail(std::string_view what) {
    failed_ = true;
    throw InputError(fmt::format("{}: {}: {}", bag_.string(), what, std::strerror(errno)));
  }

  void discard() noexcept {
    if (file_ != nullptr) std::fclose(std::exchange(file_, nullptr));
    std::error_code ignored;
    std::filesystem::remove(tmp_, ignored);
  }

  std::filesystem::path bag_;
  std::filesystem::path tmp_;  // written there, renamed to bag_ once complete
  std::FILE* file_ = nullptr;
  std::uint64_t pos_ = 0;  // bytes written so far = file position while appending
  bool failed_ = false;
  int uncaught_at_start_ = std::uncaught_exceptions();
  std::vector<Connection> connections_;  // index = connection id = topic id
  std::string chunk_;                    // data of the open chunk
  BagTime chunk_start_, chunk_end_;
  std::map<std::uint32_t, std::vector<IndexEntry>> chunk_index_;  // connection -> its messages in chunk_
  std::vector<ChunkInfo> chunks_;
};

}  // namespace

std::unique_ptr<MessageLogWriter> create_ros1_bag(const std::filesystem::path& bag) {
  return std::make_unique<Ros1BagWriter>(bag);
}

}  // namespace perennial::sensor::recording
