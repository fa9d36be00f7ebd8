// ROS 1 bags read with Debian's librosbag_storage: it handles bz2/lz4 chunks and the index, we only copy
// each message's serialized bytes out. The only file that includes the rosbag headers.
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <span>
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
  // "#ROSBAG V2.0" (BagWalk refuses other versions, e.g. the older "#ROSRECORD V1.2").
  if (start.starts_with("#ROSBAG V") || start.starts_with("#ROSRECORD V")) return;
  throw InputError(
      fmt::format("{}: not a ROS 1 bag (no '#ROSBAG V2.0' magic; {})", bag.string(), describe_start(start)));
}

// ---- The walk before librosbag.
// librosbag parses record headers with ros::Header::parse (Debian's cpp_common), which trusts each field's
// length: a length past the end of the header reads up to 1 MB beyond the buffer (found by fuzzing, an
// ASan heap-buffer-overflow). So the bag is walked once first: every record header and connection header,
// inside the chunks too, and every offset librosbag seeks to (index_pos, chunk_pos, the message offsets
// of the index records) are checked. Sizes are bounded before anything is allocated.
constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;               // record headers are ~100 bytes
constexpr std::uint32_t kMaxConnectionBytes = 16u << 20;          // a connection header with definitions
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{1} << 30;  // uncompressed chunk (rosbag: 768 kB)
constexpr std::string_view kMagic = "#ROSBAG V2.0\n";

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (const char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

using Fields = std::map<std::string, std::string, std::less<>>;

class BagWalk {
 public:
  explicit BagWalk(const std::filesystem::path& bag) : bag_(bag), in_(bag, std::ios::binary) {
    std::error_code ec;
    size_ = std::filesystem::file_size(bag, ec);
    if (!in_ || ec) throw InputError(fmt::format("{}: cannot open: {}", bag.string(), std::strerror(errno)));
  }

  void run() {
    std::string magic(kMagic.size(), '\0');
    if (!in_.read(magic.data(), static_cast<std::streamsize>(magic.size())))
      fail_truncated("inside the '#ROSBAG V2.0' line");
    if (magic != kMagic)
      throw InputError(fmt::format("{}: not a ROS 1 bag of format 2.0 (only 2.0 is read)", bag_.string()));
    std::uint64_t pos = kMagic.size();
    std::uint64_t index_pos = 0;
    std::set<std::uint64_t> records, chunks;
    std::set<std::uint32_t> chunk_messages;  // message offsets of the last chunk
    std::vector<std::uint8_t> header, data;
    while (pos < size_) {
      records.insert(pos);
      const std::uint32_t header_len = read_u32(pos);
      if (header_len > kMaxHeaderBytes)
        fail(pos, fmt::format("a header of {} bytes (at most {})", header_len, kMaxHeaderBytes));
      if (size_ - pos - 4 < std::uint64_t{header_len} + 4)
        fail_truncated(fmt::format("record at offset {}", pos));
      read_bytes(header, header_len);
      const Fields f = fields(header, pos, "header");
      const std::uint32_t data_len = read_u32(pos + 4 + header_len);
      const std::uint64_t data_pos = pos + 8 + header_len;
      if (size_ - data_pos < data_len) fail_truncated(fmt::format("record at offset {}", pos));
      const std::uint8_t op = op_of(f, pos);
      if (op == 0x03) {  // bag header
        index_pos = u64(f, "index_pos", pos);
        if (index_pos == 0)
          throw InputError(fmt::format(
              "{}: the ROS 1 bag has no index (recording interrupted? `rosbag reindex` repairs it)",
              bag_.string()));
      } else if (op == 0x07) {  // connection: its data is a header too
        if (data_len > kMaxConnectionBytes)
          fail(pos, fmt::format("a connection header of {} bytes", data_len));
        read_bytes(data, data_len);
        (void)fields(data, pos, "connection header");
      } else if (op == 0x05) {  // chunk
        chunks.insert(pos);
        const std::uint64_t size = u32(f, "size", pos);
        if (size > kMaxChunkBytes)
          fail(pos, fmt::format("a chunk of {} bytes (at most {})", size, kMaxChunkBytes));
        read_bytes(data, data_len);
        chunk_messages = walk_chunk(decompress(value(f, "compression", pos), data, size, pos), pos);
      } else if (op == 0x04) {  // index of the chunk before: (time, offset) of each message
        const std::uint32_t count = u32(f, "count", pos);
        if (u32(f, "ver", pos) != 1) fail(pos, "an index record of a version other than 1");
        if (data_len / 12 < count)
          fail(pos, fmt::format("an index record of {} entries in {} bytes", count, data_len));
        read_bytes(data, std::size_t{count} * 12);
        for (std::uint32_t k = 0; k < count; ++k) {
          const std::uint32_t offset = le32(data.data() + 12 * k + 8);
          if (!chunk_messages.contains(offset))
            fail(pos,
                 fmt::format("an index entry pointing at offset {}, not a message of its chunk", offset));
        }
      } else if (op == 0x06) {  // chunk info
        const std::uint64_t chunk_pos = u64(f, "chunk_pos", pos);
        if (!chunks.contains(chunk_pos))
          fail(pos, fmt::format("chunk_pos {} that is not a chunk", chunk_pos));
        if (data_len / 8 < u32(f, "count", pos)) fail(pos, "a chunk info with more entries than bytes");
      }
      pos = data_pos + data_len;
      in_.seekg(static_cast<std::streamoff>(pos));
    }
    if (index_pos == 0) fail_truncated("before the bag header record");
    if (index_pos != size_ && !records.contains(index_pos))
      throw InputError(fmt::format("{}: damaged ROS 1 bag: index_pos {} is not the offset of a record",
                                   bag_.string(), index_pos));
  }

 private:
  [[noreturn]] void fail(std::uint64_t record, const std::string& what) const {
    throw InputError(
        fmt::format("{}: damaged ROS 1 bag: record at offset {} has {}", bag_.string(), record, what));
  }
  [[noreturn]] void fail_truncated(const std::string& where) const {
    throw InputError(fmt::format("{}: truncated ROS 1 bag ({} bytes; cut {})", bag_.string(), size_, where));
  }
  std::uint32_t read_u32(std::uint64_t at) {
    if (size_ < 4 || at > size_ - 4) fail_truncated(fmt::format("at offset {}", at));
    std::array<std::uint8_t, 4> b{};
    in_.seekg(static_cast<std::streamoff>(at));
    if (!in_.read(reinterpret_cast<char*>(b.data()), 4)) fail_truncated(fmt::format("at offset {}", at));
    return le32(b.data());
  }
  void read_bytes(std::vector<std::uint8_t>& out, std::size_t n) {
    out.resize(n);
    if (!in_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n)))
      throw InputError(fmt::format("{}: read error: {}", bag_.string(), std::strerror(errno)));
  }
  // The fields of a header, as ros::Header::parse reads them, each checked to lie inside it.
  Fields fields(std::span<const std::uint8_t> h, std::uint64_t record, std::string_view what) const {
    Fields out;
    std::size_t p = 0;
    while (p < h.size()) {
      if (h.size() - p < 4) fail(record, fmt::format("a {} whose last field length is cut", what));
      const std::uint32_t len = le32(h.data() + p);
      p += 4;
      if (len > h.size() - p)
        fail(record, fmt::format("a {} field of {} bytes in the {} bytes left", what, len, h.size() - p));
      const std::string_view field(reinterpret_cast<const char*>(h.data() + p), len);
      p += len;
      const auto eq = field.find('=');
      if (eq == std::string_view::npos) fail(record, fmt::format("a {} field without '='", what));
      out.emplace(std::string(field.substr(0, eq)), std::string(field.substr(eq + 1)));
    }
    return out;
  }
  const std::string& value(const Fields& f, const char* name, std::uint64_t record) const {
    const auto it = f.find(name);
    if (it == f.end()) fail(record, fmt::format("no '{}' field", name));
    return it->second;
  }
  std::uint8_t op_of(const Fields& f, std::uint64_t record) const {
    const std::string& v = value(f, "op", record);
    if (v.size() != 1) fail(record, "an 'op' field that is not one byte");
    return static_cast<std::uint8_t>(v[0]);
  }
  std::uint32_t u32(const Fields& f, const char* name, std::uint64_t record) const {
    const std::string& v = value(f, name, record);
    if (v.size() != 4) fail(record, fmt::format("a '{}' field of {} bytes, not 4", name, v.size()));
    return le32(reinterpret_cast<const std::uint8_t*>(v.data()));
  }
  std::uint64_t u64(const Fields& f, const char* name, std::uint64_t record) const {
    const std::string& v = value(f, name, record);
    if (v.size() != 8) fail(record, fmt::format("a '{}' field of {} bytes, not 8", name, v.size()));
    const auto* b = reinterpret_cast<const std::uint8_t*>(v.data());
    return le32(b) | static_cast<std::uint64_t>(le32(b + 4)) << 32;
  }
  std::vector<std::uint8_t> decompress(const std::string& compression, std::vector<std::uint8_t>& data,
                                       std::uint64_t size, std::uint64_t record) const {
    std::vector<std::uint8_t> out;
    if (compression == "none") {
      if (data.size() != size)
        fail(record, fmt::format("a chunk of {} bytes that says {}", data.size(), size));
      out.swap(data);
    } else if (compression == "lz4") {  // roslz4 writes LZ4 frames
      out.resize(size);
      LZ4F_dctx* raw = nullptr;
      if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) throw std::bad_alloc();
      const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(
          raw, &LZ4F_freeDecompressionContext);
      std::size_t in_pos = 0, out_pos = 0, hint = 1;
      while (hint != 0) {
        std::size_t dst = out.size() - out_pos, src = data.size() - in_pos;
        hint = LZ4F_decompress(ctx.get(), out.data() + out_pos, &dst, data.data() + in_pos, &src, nullptr);
        if (LZ4F_isError(hint))
          fail(record, fmt::format("a corrupt lz4 chunk ({})", LZ4F_getErrorName(hint)));
        in_pos += src;
        out_pos += dst;
        if (hint != 0 && src == 0 && dst == 0)
          fail(record, "an lz4 chunk that is cut or larger than it says");
      }
      if (out_pos != size) fail(record, fmt::format("an lz4 chunk of {} bytes that says {}", out_pos, size));
    } else if (compression == "bz2") {
      out = bunzip2(data, size, record);
    } else {
      fail(record, fmt::format("a chunk compressed with '{}' (none, bz2 and lz4 are read)", compression));
    }
    return out;
  }
  // libbz2 is not linked into the library: the bzip2 tool decompresses (as for CARMEN logs).
  std::vector<std::uint8_t> bunzip2(const std::vector<std::uint8_t>& data, std::uint64_t size,
                                    std::uint64_t record) const {
    const std::filesystem::path tmp = std::filesystem::temp_directory_path() /
                                      fmt::format("perennial_bag_chunk_{}_{}.bz2", ::getpid(), record);
    std::ofstream(tmp, std::ios::binary)
        .write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    struct Remove {
      const std::filesystem::path& p;
      ~Remove() {
        std::error_code ignored;
        std::filesystem::remove(p, ignored);
      }
    } remove{tmp};
    FILE* pipe = ::popen(("bzip2 -dc " + shell_quote(tmp.string()) + " 2>/dev/null").c_str(), "r");
    if (pipe == nullptr) throw InputError(fmt::format("{}: cannot run bzip2 -dc", bag_.string()));
    std::vector<std::uint8_t> out(size + 1);  // one byte more: a chunk larger than it says is seen
    std::size_t got = 0;
    while (got < out.size()) {
      const std::size_t n = std::fread(out.data() + got, 1, out.size() - got, pipe);
      if (n == 0) break;
      got += n;
    }
    const int status = ::pclose(pipe);
    if (got != size || status != 0)
      fail(record, fmt::format("a bz2 chunk that does not decompress to the {} bytes it says", size));
    out.resize(size);
    return out;
  }
  // The records of a chunk; returns the offsets of its message data records.
  std::set<std::uint32_t> walk_chunk(const std::vector<std::uint8_t>& c, std::uint64_t chunk) const {
    std::set<std::uint32_t> messages;
    std::size_t p = 0;
    while (p < c.size()) {
      if (c.size() - p < 4) fail(chunk, fmt::format("a chunk record at {} that is cut", p));
      const std::uint32_t header_len = le32(c.data() + p);
      if (header_len > c.size() - p - 4 || c.size() - p - 4 - header_len < 4)
        fail(chunk, fmt::format("a chunk record at {} whose header overruns the chunk", p));
      const std::span<const std::uint8_t> header(c.data() + p + 4, header_len);
      const Fields f = fields(header, chunk, "chunk record header");
      const std::uint32_t data_len = le32(c.data() + p + 4 + header_len);
      const std::size_t data_pos = p + 8 + header_len;
      if (data_len > c.size() - data_pos)
        fail(chunk, fmt::format("a chunk record at {} whose data overruns the chunk", p));
      const std::uint8_t op = op_of(f, chunk);
      if (op == 0x02) messages.insert(static_cast<std::uint32_t>(p));
      if (op == 0x07)
        (void)fields(std::span<const std::uint8_t>(c.data() + data_pos, data_len), chunk,
                     "connection header");
      p = data_pos + data_len;
    }
    return messages;
  }

  const std::filesystem::path& bag_;
  std::ifstream in_;
  std::uint64_t size_ = 0;
};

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
    BagWalk(bag).run();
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
