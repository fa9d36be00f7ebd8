// MCAP writer after the public specification (https://mcap.dev/spec), ros2 profile: ros2msg schemas, CDR
// channels, messages in ~1 MiB chunks (each followed by its message indexes), then a summary section
// (schemas, channels, statistics, chunk indexes) with summary offsets, so that Foxglove and ros2 bag read
// the file by its index. CRCs are computed (zlib). The file is written under a temporary name and renamed
// into place by close(), so a failed conversion never leaves a file that looks complete.
#include <fcntl.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <spdlog/spdlog.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <map>
#include <stdexcept>
#include <string_view>
#include <tuple>

#include "perennial/core/error.hpp"
#include "perennial/core/version.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/mcap_format.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"

namespace perennial::sensor::recording {
namespace {

using namespace mcap;                         // the record layout (mcap_format.hpp)
constexpr std::size_t kChunkSize = 1u << 20;  // uncompressed bytes per chunk: the usual MCAP writers' size
constexpr int kZstdLevel = 1;                 // speed over ratio: lidar recordings are large

// The QoS rosbag2 records for a reliable, volatile publisher with default durations: the ros2 profile
// requires the key, and `ros2 bag play` republishes with it.
constexpr std::string_view kQos =
    "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n  deadline:\n    sec: 9223372036\n"
    "    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: 1\n"
    "  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
    "  avoid_ros_namespace_conventions: false";

/// Little-endian serialization of record fields.
struct Bytes {
  std::vector<std::uint8_t> b;
  void u8(std::uint8_t v) { b.push_back(v); }
  void u16(std::uint16_t v) { little(v, 2); }
  void u32(std::uint32_t v) { little(v, 4); }
  void u64(std::uint64_t v) { little(v, 8); }
  void string(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  }
  void raw(std::span<const std::uint8_t> s) { b.insert(b.end(), s.begin(), s.end()); }
  /// Opcode and length of a record whose content follows (length known up front).
  void record(std::uint8_t op, std::uint64_t length) {
    u8(op);
    u64(length);
  }
  void little(std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
};

std::uint64_t nanoseconds(double s) {  // whole seconds apart so the fraction keeps its precision
  const double whole = std::floor(s);
  const auto ns = static_cast<std::uint64_t>(std::llround((s - whole) * 1e9));
  return static_cast<std::uint64_t>(whole) * 1'000'000'000u + ns;
}

std::vector<std::uint8_t> compress(McapCompression compression, std::span<const std::uint8_t> in,
                                   const std::string& file) {
  std::vector<std::uint8_t> out;
  if (compression == McapCompression::kLz4) {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = in.size();
    out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
    const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) throw std::runtime_error(fmt::format("{}: lz4: {}", file, LZ4F_getErrorName(n)));
    out.resize(n);
  } else {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), kZstdLevel);
    if (ZSTD_isError(n)) throw std::runtime_error(fmt::format("{}: zstd: {}", file, ZSTD_getErrorName(n)));
    out.resize(n);
  }
  return out;
}

std::string_view compression_name(McapCompression c) {
  return c == McapCompression::kLz4 ? "lz4" : c == McapCompression::kZstd ? "zstd" : "";
}

std::filesystem::path temp_path_for(const std::filesystem::path& path) {
  static std::atomic<unsigned> counter{0};
  return path.parent_path() / fmt::format(".{}.tmp.{}.{}", path.filename().string(), ::getpid(), counter++);
}

class McapWriter final : public MessageLogWriter {
 public:
  McapWriter(const std::filesystem::path& file, McapCompression compression)
      : path_(file), temp_(temp_path_for(file)), compression_(compression) {
    file_ = std::fopen(temp_.c_str(), "wb");
    if (file_ == nullptr)
      throw std::runtime_error(fmt::format("{}: cannot create: {}", path_.string(), std::strerror(errno)));
    put(kMagic);
    Bytes header;
    const std::string library = std::string("perennial ") + version();
    header.record(kHeader, 4 + 4 + 4 + library.size());
    header.string("ros2");
    header.string(library);
    put(header.b);
  }

  ~McapWriter() override {
    if (file_ == nullptr) return;
    if (std::uncaught_exceptions() > exceptions_at_start_) {  // unwinding: the recording is incomplete
      discard();
      return;
    }
    try {
      close();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      discard();
    }
  }

  McapWriter(const McapWriter&) = delete;
  McapWriter& operator=(const McapWriter&) = delete;

  std::size_t add_topic(const TopicToWrite& topic) override {
    const MessageSchema* schema = find_message_schema(topic.type);
    if (schema == nullptr)
      throw OptionsError(fmt::format("{}: topic {}: perennial cannot write messages of type '{}'",
                                     path_.string(), topic.name, topic.type));
    for (std::size_t i = 0; i < channels_.size(); ++i) {
      if (channels_[i].topic != topic.name) continue;
      if (channels_[i].type != schema->type)
        throw OptionsError(fmt::format("{}: topic {} added twice, as {} and as {}", path_.string(),
                                       topic.name, channels_[i].type, topic.type));
      return i;
    }
    if (channels_.size() >= 0xFFFF) throw OptionsError(fmt::format("{}: too many topics", path_.string()));
    ensure_open();
    auto known = std::find_if(schemas_.begin(), schemas_.end(),
                              [&](const SchemaEntry& s) { return s.schema == schema; });
    if (known == schemas_.end()) {
      schemas_.push_back({static_cast<std::uint16_t>(schemas_.size() + 1), schema});
      known = schemas_.end() - 1;
      put(schema_record(*known).b);  // in the data section too, for readers that scan
    }
    channels_.push_back({static_cast<std::uint16_t>(channels_.size() + 1), known->id, topic.name,
                         std::string(schema->type), 0});
    put(channel_record(channels_.back()).b);
    return channels_.size() - 1;
  }

  void write(std::size_t id, double stamp, std::span<const std::uint8_t> data) override {
    ensure_open();
    if (id >= channels_.size())
      throw std::out_of_range(
          fmt::format("{}: write to topic {} of {}", path_.string(), id, channels_.size()));
    ChannelEntry& ch = channels_[id];
    if (!std::isfinite(stamp) || stamp < 0.0 || stamp >= 1.8e10)
      throw InputError(
          fmt::format("{}: topic {}: record time {} s is not a UNIX time", path_.string(), ch.topic, stamp));
    const std::uint64_t t = nanoseconds(stamp);
    if (t < last_time_)
      throw InputError(
          fmt::format("{}: topic {}: record time {:.9f} s is before the previous message's ({:.9f} s)",
                      path_.string(), ch.topic, stamp, static_cast<double>(last_time_) * 1e-9));
    last_time_ = t;

    chunk_index_[ch.id].emplace_back(t, chunk_.b.size());
    chunk_.record(kMessage, 2 + 4 + 8 + 8 + data.size());
    chunk_.u16(ch.id);
    chunk_.u32(ch.sequence++);
    chunk_.u64(t);  // log time
    chunk_.u64(t);  // publish time: unknown, the log time as the specification asks
    chunk_.raw(data);
    if (chunk_messages_++ == 0) chunk_start_ = t;
    chunk_end_ = t;
    ++ch.count;
    if (message_count_++ == 0) first_time_ = t;
    if (chunk_.b.size() >= kChunkSize) flush_chunk();
  }

  void close() override {
    if (file_ == nullptr) return;
    flush_chunk();
    Bytes end;
    end.record(kDataEnd, 4);
    end.u32(static_cast<std::uint32_t>(crc_));  // CRC of everything before this record
    put(end.b);
    write_summary();
    if (std::fflush(file_) != 0 || ::fsync(::fileno(file_)) != 0) fail("cannot write");
    const int closed = std::fclose(file_);
    file_ = nullptr;
    if (closed != 0) {
      std::remove(temp_.c_str());
      throw std::runtime_error(fmt::format("{}: cannot close: {}", path_.string(), std::strerror(errno)));
    }
    if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
      const int err = errno;
      std::remove(temp_.c_str());
      throw std::runtime_error(
          fmt::format("{}: cannot rename into place: {}", path_.string(), std::strerror(err)));
    }
    const int dir =
        ::open(path_.parent_path().empty() ? "." : path_.parent_path().c_str(), O_RDONLY | O_DIRECTORY);
    if (dir >= 0) {  // best effort: the rename itself made durable
      ::fsync(dir);
      ::close(dir);
    }
  }

  [[nodiscard]] Serialization serialization() const override { return Serialization::kCdr; }

 private:
  struct SchemaEntry {
    std::uint16_t id;
    const MessageSchema* schema;
  };
  struct ChannelEntry {
    std::uint16_t id;
    std::uint16_t schema_id;
    std::string topic;
    std::string type;  ///< ROS 1 spelling
    std::uint32_t sequence;
    std::uint64_t count = 0;
  };
  struct ChunkIndexEntry {
    std::uint64_t start_time, end_time, offset, length;
    std::vector<std::pair<std::uint16_t, std::uint64_t>> index_offsets;
    std::uint64_t index_length, compressed_size, uncompressed_size;
  };

  void ensure_open() const {
    if (file_ == nullptr) throw std::logic_error(fmt::format("{}: written after close()", path_.string()));
  }

  [[noreturn]] void fail(std::string_view what) {
    const std::string message = fmt::format("{}: {}: {}", path_.string(), what, std::strerror(errno));
    discard();
    throw std::runtime_error(message);
  }

  void discard() {
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
    std::remove(temp_.c_str());
  }

  // Appends to the file, keeping the position and the running CRC (data section, then summary).
  void put(std::span<const std::uint8_t> bytes) {
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
      fail("cannot write");
    crc_ = crc32_z(crc_, bytes.data(), bytes.size());
    position_ += bytes.size();
  }

  Bytes schema_record(const SchemaEntry& s) const {
    Bytes r;
    const std::string_view name = s.schema->ros2_type;
    const std::string_view text = s.schema->ros2_definition;
    r.record(kSchema, 2 + 4 + name.size() + 4 + 7 + 4 + text.size());
    r.u16(s.id);
    r.string(name);
    r.string("ros2msg");
    r.string(text);
    return r;
  }

  Bytes channel_record(const ChannelEntry& ch) const {
    Bytes r;
    const std::string_view key = "offered_qos_profiles";
    const std::uint64_t metadata = 4 + key.size() + 4 + kQos.size();
    r.record(kChannel, 2 + 2 + 4 + ch.topic.size() + 4 + 3 + 4 + metadata);
    r.u16(ch.id);
    r.u16(ch.schema_id);
    r.string(ch.topic);
    r.string("cdr");
    r.u32(static_cast<std::uint32_t>(metadata));
    r.string(key);
    r.string(kQos);
    return r;
  }

  // Writes the open chunk (compressed) and its message indexes, one per channel.
  void flush_chunk() {
    if (chunk_messages_ == 0) return;
    const std::string_view name = compression_name(compression_);
    std::vector<std::uint8_t> packed;
    if (compression_ != McapCompression::kNone) packed = compress(compression_, chunk_.b, path_.string());
    const std::span<const std::uint8_t> records = compression_ == McapCompression::kNone ? chunk_.b : packed;

    ChunkIndexEntry index{chunk_start_, chunk_end_, position_, 0, {}, 0, records.size(), chunk_.b.size()};
    Bytes head;
    const std::uint64_t length = 8 + 8 + 8 + 4 + 4 + name.size() + 8 + records.size();
    head.record(kChunk, length);
    head.u64(chunk_start_);
    head.u64(chunk_end_);
    head.u64(chunk_.b.size());
    head.u32(static_cast<std::uint32_t>(crc32_z(0, chunk_.b.data(), chunk_.b.size())));
    head.string(name);
    head.u64(records.size());
    put(head.b);
    put(records);
    index.length = 9 + length;

    const std::uint64_t index_start = position_;
    for (const auto& [channel, entries] : chunk_index_) {
      Bytes r;
      r.record(kMessageIndex, 2 + 4 + 16 * entries.size());
      r.u16(channel);
      r.u32(static_cast<std::uint32_t>(16 * entries.size()));
      for (const auto& [time, offset] : entries) {
        r.u64(time);
        r.u64(offset);
      }
      index.index_offsets.emplace_back(channel, position_);
      put(r.b);
    }
    index.index_length = position_ - index_start;
    chunks_.push_back(std::move(index));
    chunk_.b.clear();
    chunk_index_.clear();
    chunk_messages_ = 0;
  }

  // Summary section grouped by opcode, a Summary Offset per group, then the Footer and the magic.
  void write_summary() {
    const std::uint64_t summary_start = position_;
    crc_ = crc32_z(0, nullptr, 0);  // from here the CRC is the summary's
    std::vector<std::tuple<std::uint8_t, std::uint64_t, std::uint64_t>> groups;
    const auto group = [&](std::uint8_t op, const auto& write_records) {
      const std::uint64_t start = position_;
      write_records();
      if (position_ > start) groups.emplace_back(op, start, position_ - start);
    };
    group(kSchema, [&] {
      for (const SchemaEntry& s : schemas_) put(schema_record(s).b);
    });
    group(kChannel, [&] {
      for (const ChannelEntry& ch : channels_) put(channel_record(ch).b);
    });
    group(kStatistics, [&] {
      Bytes r;
      r.record(kStatistics, 8 + 2 + 4 + 4 + 4 + 4 + 8 + 8 + 4 + 10 * channels_.size());
      r.u64(message_count_);
      r.u16(static_cast<std::uint16_t>(schemas_.size()));
      r.u32(static_cast<std::uint32_t>(channels_.size()));
      r.u32(0);  // attachments
      r.u32(0);  // metadata
      r.u32(static_cast<std::uint32_t>(chunks_.size()));
      r.u64(message_count_ > 0 ? first_time_ : 0);
      r.u64(message_count_ > 0 ? last_time_ : 0);
      r.u32(static_cast<std::uint32_t>(10 * channels_.size()));
      for (const ChannelEntry& ch : channels_) {
        r.u16(ch.id);
        r.u64(ch.count);
      }
      put(r.b);
    });
    group(kChunkIndex, [&] {
      for (const ChunkIndexEntry& c : chunks_) {
        const std::string_view name = compression_name(compression_);
        Bytes r;
        r.record(kChunkIndex, 8 * 4 + 4 + 10 * c.index_offsets.size() + 8 + 4 + name.size() + 8 + 8);
        r.u64(c.start_time);
        r.u64(c.end_time);
        r.u64(c.offset);
        r.u64(c.length);
        r.u32(static_cast<std::uint32_t>(10 * c.index_offsets.size()));
        for (const auto& [channel, offset] : c.index_offsets) {
          r.u16(channel);
          r.u64(offset);
        }
        r.u64(c.index_length);
        r.string(name);
        r.u64(c.compressed_size);
        r.u64(c.uncompressed_size);
        put(r.b);
      }
    });
    const std::uint64_t summary_offset_start = position_;
    for (const auto& [op, start, length] : groups) {
      Bytes r;
      r.record(kSummaryOffset, 1 + 8 + 8);
      r.u8(op);
      r.u64(start);
      r.u64(length);
      put(r.b);
    }
    Bytes footer;
    footer.record(kFooter, 8 + 8 + 4);
    footer.u64(summary_start);
    footer.u64(summary_offset_start);
    put(footer.b);  // the summary CRC ends here
    Bytes crc;
    crc.u32(static_cast<std::uint32_t>(crc_));
    put(crc.b);
    put(kMagic);
  }

  std::filesystem::path path_;
  std::filesystem::path temp_;
  McapCompression compression_;
  std::FILE* file_ = nullptr;
  int exceptions_at_start_ = std::uncaught_exceptions();
  std::uint64_t position_ = 0;
  uLong crc_ = crc32_z(0, nullptr, 0);

  std::vector<SchemaEntry> schemas_;
  std::vector<ChannelEntry> channels_;
  std::vector<ChunkIndexEntry> chunks_;
  std::uint64_t message_count_ = 0;
  std::uint64_t first_time_ = 0;
  std::uint64_t last_time_ = 0;

  Bytes chunk_;  ///< the open chunk's records, uncompressed
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>
      chunk_index_;  ///< log time, offset
  std::size_t chunk_messages_ = 0;
  std::uint64_t chunk_start_ = 0;
  std::uint64_t chunk_end_ = 0;
};

}  // namespace

std::unique_ptr<MessageLogWriter> create_mcap(const std::filesystem::path& file,
                                              McapCompression compression) {
  return std::make_unique<McapWriter>(file, compression);
}

}  // namespace perennial::sensor::recording
