// MCAP reader after the public specification (https://mcap.dev/spec). The file is read with pread, a chunk
// at a time (recordings reach many GB): open_mcap() takes channels and schemas from the summary section and
// the per-channel counts and times from the message indexes after each chunk when the file has them, and
// scans the data section when it does not; read() merges the chunks by log time, since chunks may overlap.
#include <fcntl.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <queue>
#include <string_view>
#include <unordered_map>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/mcap_format.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"

namespace perennial::sensor::recording {
namespace {

using namespace mcap;                                        // the record layout (mcap_format.hpp)
constexpr std::uint64_t kRecordHeader = 9;                   // opcode u8 + content length u64
constexpr std::uint64_t kFooterRecord = kRecordHeader + 20;  // summary_start, summary_offset_start, crc
constexpr std::uint64_t kMessageFields = 2 + 4 + 8 + 8;      // channel, sequence, log_time, publish_time
constexpr std::uint64_t kRunLimit = 16u << 20;  // messages outside chunks are read in runs of this size

double seconds(std::uint64_t ns) {
  return static_cast<double>(ns / 1'000'000'000u) + 1e-9 * static_cast<double>(ns % 1'000'000'000u);
}

// Bounds-checked little-endian reads over one record's content. Errors read "<prefix><offset>: what",
// the prefix naming the file (and chunk) so that building it costs nothing per record.
class Cursor {
 public:
  Cursor(std::span<const std::uint8_t> bytes, std::string_view prefix, std::uint64_t offset)
      : bytes_(bytes), prefix_(prefix), offset_(offset) {}

  std::uint8_t u8() { return take(1)[0]; }
  std::uint16_t u16() { return static_cast<std::uint16_t>(little(2)); }
  std::uint32_t u32() { return static_cast<std::uint32_t>(little(4)); }
  std::uint64_t u64() { return little(8); }
  std::string_view string() {
    const std::span<const std::uint8_t> s = take(u32());
    return {reinterpret_cast<const char*>(s.data()), s.size()};
  }
  std::span<const std::uint8_t> take(std::uint64_t n) {
    if (n > remaining())
      fail(fmt::format("a field runs past the end of its record ({} bytes, {} left)", n, remaining()));
    const auto s = bytes_.subspan(pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    return s;
  }
  [[nodiscard]] std::uint64_t remaining() const { return bytes_.size() - pos_; }
  [[nodiscard]] std::size_t position() const { return pos_; }
  [[noreturn]] void fail(std::string_view what) const {
    throw InputError(fmt::format("{}{}: {}", prefix_, offset_, what));
  }

 private:
  std::uint64_t little(int n) {
    const auto s = take(static_cast<std::uint64_t>(n));
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | s[static_cast<std::size_t>(i)];
    return v;
  }

  std::span<const std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::string_view prefix_;
  std::uint64_t offset_;
};

// The file, read with pread: thread-safe and without a file position, so read() can stay const.
class File {
 public:
  explicit File(const std::filesystem::path& path) : path_(path.string()) {
    io::require_regular_file(path, "MCAP file");  // before open: opening a FIFO blocks
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw InputError(fmt::format("{}: cannot open: {}", path_, std::strerror(errno)));
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw InputError(fmt::format("{}: not a regular file", path_));
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~File() { ::close(fd_); }
  File(const File&) = delete;
  File& operator=(const File&) = delete;

  [[nodiscard]] const std::string& name() const { return path_; }
  [[nodiscard]] std::uint64_t size() const { return size_; }

  /// Bytes [offset, offset + n), which the caller has checked lie in the file.
  [[nodiscard]] std::vector<std::uint8_t> read(std::uint64_t offset, std::uint64_t n) const {
    std::vector<std::uint8_t> out(static_cast<std::size_t>(n));
    std::size_t done = 0;
    while (done < out.size()) {
      const ssize_t got =
          ::pread(fd_, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0)
        throw InputError(fmt::format("{}: cannot read {} bytes at offset {}: {}", path_, n, offset,
                                     got < 0 ? std::strerror(errno) : "the file got shorter"));
      done += static_cast<std::size_t>(got);
    }
    return out;
  }

 private:
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

struct RecordHeader {
  std::uint8_t op = 0;
  std::uint64_t offset = 0;  ///< of the opcode in the file
  std::uint64_t length = 0;  ///< of the content, which follows the 9-byte header
  [[nodiscard]] std::uint64_t content() const { return offset + kRecordHeader; }
  [[nodiscard]] std::uint64_t end() const { return content() + length; }
};

// The record header at `offset`; the record must end by `end` (the end of its section).
RecordHeader record_at(const File& file, std::uint64_t offset, std::uint64_t end) {
  if (end < kRecordHeader || offset > end - kRecordHeader)
    throw InputError(fmt::format("{}: record at offset {}: truncated header (the section ends at {})",
                                 file.name(), offset, end));
  const std::vector<std::uint8_t> h = file.read(offset, kRecordHeader);
  RecordHeader r;
  r.op = h[0];
  r.offset = offset;
  for (int i = 8; i >= 1; --i) r.length = (r.length << 8) | h[static_cast<std::size_t>(i)];
  if (r.length > end - r.content())
    throw InputError(
        fmt::format("{}: record at offset {} (opcode 0x{:02x}): {} bytes long, past the end of "
                    "its section at {} (truncated or corrupt)",
                    file.name(), offset, r.op, r.length, end));
  return r;
}

struct Schema {
  std::string name;
  std::string encoding;
};

struct Channel {
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;
};

Schema parse_schema(Cursor& c, std::uint16_t& id) {
  id = c.u16();
  Schema s;
  s.name = c.string();
  s.encoding = c.string();
  c.take(c.u32());  // the definition: perennial knows its types
  return s;
}

Channel parse_channel(Cursor& c, std::uint16_t& id) {
  id = c.u16();
  Channel ch;
  ch.schema_id = c.u16();
  ch.topic = c.string();
  ch.message_encoding = c.string();
  c.take(c.u32());  // metadata map
  return ch;
}

/// A message found in records: its channel, log time and where its data lies in those records.
struct MessageRef {
  std::uint64_t log_time = 0;
  std::size_t data_offset = 0;
  std::size_t data_size = 0;
  std::uint16_t channel = 0;
};

// Walks records (a chunk's decompressed content, or a run of the data section): Schema and Channel go to
// `on_schema` / `on_channel`, Message to `on_message`; other records are skipped.
template <typename OnSchema, typename OnChannel, typename OnMessage>
void walk_records(std::span<const std::uint8_t> records, std::string_view prefix, OnSchema&& on_schema,
                  OnChannel&& on_channel, OnMessage&& on_message) {
  std::size_t pos = 0;
  while (pos < records.size()) {
    Cursor head(records.subspan(pos), prefix, pos);
    const std::uint8_t op = head.u8();
    const std::uint64_t length = head.u64();
    Cursor c(head.take(length), prefix, pos);
    if (op == kSchema) {
      std::uint16_t id = 0;
      Schema s = parse_schema(c, id);
      on_schema(id, std::move(s), c);
    } else if (op == kChannel) {
      std::uint16_t id = 0;
      Channel ch = parse_channel(c, id);
      on_channel(id, std::move(ch), c);
    } else if (op == kMessage) {
      MessageRef m;
      m.channel = c.u16();
      c.u32();  // sequence
      m.log_time = c.u64();
      c.u64();  // publish time
      m.data_offset = pos + kRecordHeader + kMessageFields;
      m.data_size = static_cast<std::size_t>(c.remaining());
      on_message(m, c);
    }
    pos += static_cast<std::size_t>(kRecordHeader + length);
  }
}

// Decompresses into a buffer grown as output comes (never past the declared size), so a corrupt size
// field cannot make a huge allocation.
class Inflater {
 public:
  Inflater(std::uint64_t declared, std::size_t input, std::string_view where)
      : declared_(declared), where_(where) {
    out_.resize(static_cast<std::size_t>(
        std::min<std::uint64_t>(declared, std::max<std::uint64_t>(input * 4, 1u << 20))));
  }
  std::uint8_t* free_space() { return out_.data() + used_; }
  std::size_t free_size() const { return out_.size() - used_; }
  void produced(std::size_t n) { used_ += n; }
  /// The decoder made no progress: it needs more room, or more input than there is.
  void stalled(std::string_view codec) {
    if (free_size() > 0) fail(fmt::format("{}: truncated or corrupt data", codec));
    if (out_.size() >= declared_) fail(fmt::format("{}: more than the declared {} bytes", codec, declared_));
    out_.resize(static_cast<std::size_t>(std::min<std::uint64_t>(declared_, 2 * std::uint64_t{out_.size()})));
  }
  std::vector<std::uint8_t> finish() {
    if (used_ != declared_)
      fail(fmt::format("decompresses to {} bytes, not the declared {}", used_, declared_));
    return std::move(out_);
  }
  [[noreturn]] void fail(std::string_view what) const {
    throw InputError(fmt::format("{}: {}", where_, what));
  }

 private:
  std::uint64_t declared_;
  std::string_view where_;
  std::vector<std::uint8_t> out_;
  std::size_t used_ = 0;
};

std::vector<std::uint8_t> decompress_lz4(std::span<const std::uint8_t> in, std::uint64_t declared,
                                         std::string_view where) {
  Inflater out(declared, in.size(), where);
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) out.fail("lz4: out of memory");
  const std::unique_ptr<LZ4F_dctx, decltype(&LZ4F_freeDecompressionContext)> ctx(
      raw, &LZ4F_freeDecompressionContext);
  std::size_t pos = 0;
  std::size_t hint = 1;  // 0 once a frame is complete
  while (pos < in.size() || hint != 0) {
    std::size_t dst = out.free_size();
    std::size_t src = in.size() - pos;
    hint = LZ4F_decompress(ctx.get(), out.free_space(), &dst, in.data() + pos, &src, nullptr);
    if (LZ4F_isError(hint)) out.fail(fmt::format("lz4: {}", LZ4F_getErrorName(hint)));
    pos += src;
    out.produced(dst);
    if (src == 0 && dst == 0) out.stalled("lz4");
  }
  return out.finish();
}

std::vector<std::uint8_t> decompress_zstd(std::span<const std::uint8_t> in, std::uint64_t declared,
                                          std::string_view where) {
  Inflater out(declared, in.size(), where);
  const std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> ctx(ZSTD_createDCtx(), &ZSTD_freeDCtx);
  if (!ctx) out.fail("zstd: out of memory");
  ZSTD_inBuffer src{in.data(), in.size(), 0};
  std::size_t hint = 1;  // 0 once a frame is complete and flushed
  while (src.pos < src.size || hint != 0) {
    ZSTD_outBuffer dst{out.free_space(), out.free_size(), 0};
    const std::size_t before = src.pos;
    hint = ZSTD_decompressStream(ctx.get(), &dst, &src);
    if (ZSTD_isError(hint)) out.fail(fmt::format("zstd: {}", ZSTD_getErrorName(hint)));
    out.produced(dst.pos);
    if (src.pos == before && dst.pos == 0) out.stalled("zstd");
  }
  return out.finish();
}

/// A chunk record's content, its records decompressed (`records` points into `storage` or `content`).
struct Chunk {
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::vector<std::uint8_t> content;
  std::vector<std::uint8_t> storage;
  std::span<const std::uint8_t> records;
};

Chunk load_chunk(const File& file, const RecordHeader& r, const std::string& where) {
  Chunk chunk;
  chunk.content = file.read(r.content(), r.length);
  const std::string prefix = file.name() + ": chunk at offset ";
  Cursor c(chunk.content, prefix, r.offset);
  chunk.start_time = c.u64();
  chunk.end_time = c.u64();
  const std::uint64_t uncompressed_size = c.u64();
  const std::uint32_t crc = c.u32();
  const std::string_view compression = c.string();
  const std::span<const std::uint8_t> compressed = c.take(c.u64());
  if (compression.empty()) {
    if (compressed.size() != uncompressed_size)
      c.fail(fmt::format("uncompressed chunk of {} bytes declares {}", compressed.size(), uncompressed_size));
    chunk.records = compressed;
  } else if (compression == "lz4") {
    chunk.storage = decompress_lz4(compressed, uncompressed_size, where);
    chunk.records = chunk.storage;
  } else if (compression == "zstd") {
    chunk.storage = decompress_zstd(compressed, uncompressed_size, where);
    chunk.records = chunk.storage;
  } else {
    c.fail(fmt::format("unsupported chunk compression '{}'", compression));
  }
  if (crc != 0 && crc32_z(0, chunk.records.data(), chunk.records.size()) != crc)  // 0: CRC not computed
    throw InputError(fmt::format("{}: CRC mismatch (corrupt chunk)", where));
  if (!chunk.storage.empty()) std::vector<std::uint8_t>().swap(chunk.content);  // keep only what is read
  return chunk;
}

/// Per channel: how many messages and their first and last log time.
struct ChannelStats {
  std::uint64_t count = 0;
  std::uint64_t first = std::numeric_limits<std::uint64_t>::max();
  std::uint64_t last = 0;
  void add(std::uint64_t t) {
    ++count;
    first = std::min(first, t);
    last = std::max(last, t);
  }
  void add(const ChannelStats& o) {
    count += o.count;
    first = std::min(first, o.first);
    last = std::max(last, o.last);
  }
};

/// A stretch of the data section read as a whole: a Chunk record, or a run of records outside chunks.
struct Source {
  std::uint64_t offset = 0;  ///< of the first record
  std::uint64_t length = 0;  ///< of the records, headers included
  bool chunk = false;
  std::uint64_t start_time = 0;         ///< earliest log time in it
  std::vector<std::uint16_t> channels;  ///< with messages in it
};

class McapLog final : public MessageLog {
 public:
  explicit McapLog(const std::filesystem::path& path) : path_(path), file_(path) {
    check_start();
    if (!open_with_summary()) scan();
    build_topics();
    std::stable_sort(sources_.begin(), sources_.end(),
                     [](const Source& a, const Source& b) { return a.start_time < b.start_time; });
  }

  [[nodiscard]] std::string format() const override { return "MCAP"; }
  [[nodiscard]] const std::filesystem::path& path() const override { return path_; }
  [[nodiscard]] const std::vector<TopicInfo>& topics() const override { return topics_; }
  void read(const std::vector<std::string>& topics,
            const std::function<void(const Message&)>& on_message) const override;

 private:
  /// A source being read: its messages of the requested topics in log-time order.
  struct OpenSource {
    std::uint64_t offset = 0;
    Chunk data;
    std::vector<MessageRef> messages;
    std::size_t next = 0;
  };

  /// A chunk as the summary's Chunk Index record locates it.
  struct ChunkEntry {
    std::uint64_t start_time = 0, offset = 0, length = 0, index_length = 0;
    bool indexed = false;  ///< message indexes follow the chunk
  };

  void check_start();
  bool open_with_summary();
  void index_chunk(const ChunkEntry& e);
  void check_statistics(const std::map<std::uint16_t, std::uint64_t>& stated) const;
  void scan();
  void add_schema(std::uint16_t id, Schema s, const Cursor& where);
  void add_channel(std::uint16_t id, Channel ch, const Cursor& where);
  std::string chunk_where(std::uint64_t offset) const {
    return fmt::format("{}: chunk at offset {}", file_.name(), offset);
  }
  RecordHeader chunk_at(std::uint64_t offset, std::uint64_t length) const;
  void count_chunk(const RecordHeader& r, Source& source);
  void build_topics();
  std::unique_ptr<OpenSource> open_source(const Source& source, const std::vector<bool>& wanted) const;

  std::filesystem::path path_;
  File file_;
  std::uint64_t data_start_ = 0;  ///< after the Header record
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::map<std::uint16_t, ChannelStats> stats_;
  std::vector<Source> sources_;
  std::vector<TopicInfo> topics_;
  std::unordered_map<std::uint16_t, std::size_t> channel_topic_;  ///< channel id -> index in topics_
};

void McapLog::check_start() {
  if (file_.size() == 0) throw InputError(fmt::format("{}: empty file, not an MCAP file", file_.name()));
  const std::vector<std::uint8_t> magic = file_.read(0, std::min<std::uint64_t>(file_.size(), kMagic.size()));
  if (!std::equal(magic.begin(), magic.end(), kMagic.begin(), kMagic.end()))
    throw InputError(
        fmt::format("{}: not an MCAP file (it does not start with the MCAP magic)", file_.name()));
  const RecordHeader header = record_at(file_, kMagic.size(), file_.size());
  if (header.op != kHeader)
    throw InputError(
        fmt::format("{}: the first record is opcode 0x{:02x}, not a Header", file_.name(), header.op));
  data_start_ = header.end();
}

// Records repeat (summary, chunks); try_emplace leaves its argument alone when the id is known already.
void McapLog::add_schema(std::uint16_t id, Schema s, const Cursor& where) {
  if (id == 0) return;  // the specification: invalid, ignored
  const auto [it, added] = schemas_.try_emplace(id, std::move(s));
  if (!added && it->second.name != s.name)
    where.fail(fmt::format("schema {} redefined ('{}', then '{}')", id, it->second.name, s.name));
}

void McapLog::add_channel(std::uint16_t id, Channel ch, const Cursor& where) {
  const auto [it, added] = channels_.try_emplace(id, std::move(ch));
  if (!added && (it->second.topic != ch.topic || it->second.schema_id != ch.schema_id))
    where.fail(fmt::format("channel {} redefined ('{}', then '{}')", id, it->second.topic, ch.topic));
}

// The summary section, when the file has one with chunk indexes: the channels, and per chunk its place and
// its per-channel counts and times from its message indexes. False when the data section must be scanned.
bool McapLog::open_with_summary() {
  const std::uint64_t size = file_.size();
  if (size < data_start_ + kFooterRecord + kMagic.size()) return false;
  const std::uint64_t footer_at = size - kMagic.size() - kFooterRecord;
  const std::vector<std::uint8_t> tail = file_.read(footer_at, kFooterRecord + kMagic.size());
  if (!std::equal(kMagic.begin(), kMagic.end(), tail.end() - kMagic.size())) return false;  // no footer: scan
  const std::string footer_where = fmt::format("{}: footer at offset ", file_.name());  // outlives the cursor
  Cursor footer(tail, footer_where, footer_at);
  if (footer.u8() != kFooter || footer.u64() != 20) footer.fail("not a Footer record");
  const std::uint64_t summary_start = footer.u64();
  const std::uint64_t summary_offset_start = footer.u64();
  const std::uint32_t summary_crc = footer.u32();
  if (summary_start == 0) return false;
  const std::uint64_t summary_end = summary_offset_start != 0 ? summary_offset_start : footer_at;
  if (summary_start < data_start_ || summary_start > summary_end || summary_end > footer_at)
    footer.fail(fmt::format("summary section [{}, {}) out of the file", summary_start, summary_end));

  // The CRC covers the summary and summary offset sections and the footer up to its CRC field.
  const std::vector<std::uint8_t> summary =
      file_.read(summary_start, footer_at + kRecordHeader + 16 - summary_start);
  if (summary_crc != 0 && crc32_z(0, summary.data(), summary.size()) != summary_crc)
    throw InputError(fmt::format("{}: summary section CRC mismatch (corrupt summary)", file_.name()));

  std::vector<ChunkEntry> chunks;
  std::optional<std::map<std::uint16_t, std::uint64_t>> stated_counts;
  const std::string prefix = fmt::format("{}: summary record at offset ", file_.name());
  const auto section = std::span(summary).first(static_cast<std::size_t>(summary_end - summary_start));
  for (std::size_t pos = 0; pos < section.size();) {
    const std::uint64_t at = summary_start + pos;
    Cursor head(section.subspan(pos), prefix, at);
    const std::uint8_t op = head.u8();
    Cursor c(head.take(head.u64()), prefix, at);
    pos += static_cast<std::size_t>(kRecordHeader + c.remaining());
    std::uint16_t id = 0;
    if (op == kSchema) {
      Schema s = parse_schema(c, id);
      add_schema(id, std::move(s), c);
    } else if (op == kChannel) {
      Channel ch = parse_channel(c, id);
      add_channel(id, std::move(ch), c);
    } else if (op == kChunkIndex) {
      ChunkEntry e{};
      e.start_time = c.u64();
      c.u64();  // end time
      e.offset = c.u64();
      e.length = c.u64();
      e.indexed = !c.take(c.u32()).empty();  // message_index_offsets; the records follow the chunk
      e.index_length = c.u64();
      if (e.offset < data_start_ || e.length < kRecordHeader || e.offset > summary_start ||
          e.length > summary_start - e.offset || e.index_length > summary_start - e.offset - e.length)
        c.fail(fmt::format("chunk index points outside the data section (chunk at {}, {} bytes)", e.offset,
                           e.length));
      chunks.push_back(e);
    } else if (op == kStatistics) {
      c.take(8 + 2 + 4 + 4 + 4 + 4 + 8 + 8);  // counts and times of the whole file
      Cursor map(c.take(c.u32()), prefix, at);
      if (map.remaining() > 0) stated_counts.emplace();
      while (map.remaining() > 0) {
        const std::uint16_t channel = map.u16();
        (*stated_counts)[channel] = map.u64();
      }
    }
  }
  if (chunks.empty()) return false;  // messages outside chunks are not indexed: scan
  for (const ChunkEntry& e : chunks) index_chunk(e);
  if (stated_counts) check_statistics(*stated_counts);
  return true;
}

// A chunk's per-channel counts and times, from the message indexes after it (or the chunk itself).
void McapLog::index_chunk(const ChunkEntry& e) {
  Source source;
  source.offset = e.offset;
  source.length = e.length;
  source.chunk = true;
  source.start_time = e.start_time;
  if (!e.indexed || e.index_length == 0) {
    count_chunk(chunk_at(e.offset, e.length), source);
    sources_.push_back(std::move(source));
    return;
  }
  const std::vector<std::uint8_t> index = file_.read(e.offset + e.length, e.index_length);
  const std::string where =
      fmt::format("{}: message index after the chunk at offset {}: byte ", file_.name(), e.offset);
  std::map<std::uint16_t, ChannelStats> chunk_stats;
  Cursor walk(index, where, 0);
  while (walk.remaining() > 0) {
    const std::size_t at = walk.position();
    const std::uint8_t op = walk.u8();
    Cursor c(walk.take(walk.u64()), where, at);
    if (op != kMessageIndex) continue;
    const std::uint16_t channel = c.u16();
    Cursor entries(c.take(c.u32()), where, at);
    if (entries.remaining() % 16 != 0) entries.fail("message index entries are not 16 bytes each");
    ChannelStats& s = chunk_stats[channel];
    while (entries.remaining() > 0) {
      s.add(entries.u64());
      entries.u64();  // offset in the chunk: read() walks the whole chunk anyway
    }
  }
  for (const auto& [channel, s] : chunk_stats) {
    if (s.count == 0) continue;
    if (!channels_.contains(channel))
      throw InputError(
          fmt::format("{}: chunk at offset {} indexes messages on channel {}, which the summary "
                      "does not define",
                      file_.name(), e.offset, channel));
    stats_[channel].add(s);
    source.channels.push_back(channel);
  }
  sources_.push_back(std::move(source));
}

// The Statistics record's per-channel counts must be those of the message indexes (else: a corrupt summary).
void McapLog::check_statistics(const std::map<std::uint16_t, std::uint64_t>& stated) const {
  for (const auto& [channel, ch] : channels_) {
    const auto s = stated.find(channel);
    const auto f = stats_.find(channel);
    const std::uint64_t says = s == stated.end() ? 0 : s->second;
    const std::uint64_t holds = f == stats_.end() ? 0 : f->second.count;
    if (says != holds)
      throw InputError(
          fmt::format("{}: the statistics give {} messages on {} (channel {}), the chunks hold {}",
                      file_.name(), says, ch.topic, channel, holds));
  }
}

// The Chunk record a chunk index points at (checked only when it is read: one read fewer per chunk at open).
RecordHeader McapLog::chunk_at(std::uint64_t offset, std::uint64_t length) const {
  const RecordHeader r = record_at(file_, offset, offset + length);
  if (r.op != kChunk || r.end() != offset + length)
    throw InputError(fmt::format("{}: the chunk index points at offset {}, which holds no chunk of {} bytes",
                                 file_.name(), offset, length));
  return r;
}

// Counts a chunk's messages by decompressing it (a chunk without message indexes, or the scan).
void McapLog::count_chunk(const RecordHeader& r, Source& source) {
  const std::string where = chunk_where(r.offset);
  const Chunk chunk = load_chunk(file_, r, where);
  const std::string prefix = where + ": record at byte ";
  std::map<std::uint16_t, ChannelStats> chunk_stats;
  walk_records(
      chunk.records, prefix,
      [&](std::uint16_t id, Schema s, const Cursor& c) { add_schema(id, std::move(s), c); },
      [&](std::uint16_t id, Channel ch, const Cursor& c) { add_channel(id, std::move(ch), c); },
      [&](const MessageRef& m, const Cursor& c) {
        if (!channels_.contains(m.channel)) c.fail(fmt::format("message on undefined channel {}", m.channel));
        chunk_stats[m.channel].add(m.log_time);
      });
  source.start_time = std::numeric_limits<std::uint64_t>::max();
  for (const auto& [channel, s] : chunk_stats) {
    stats_[channel].add(s);
    source.channels.push_back(channel);
    source.start_time = std::min(source.start_time, s.first);
  }
  if (chunk_stats.empty()) source.start_time = 0;
}

// No usable summary: every record of the data section, from the Header to the Data End record.
void McapLog::scan() {
  const std::string prefix = fmt::format("{}: record at offset ", file_.name());
  std::optional<Source> run;  // the messages outside chunks being gathered
  std::map<std::uint16_t, ChannelStats> run_stats;
  const auto end_run = [&] {
    if (!run) return;
    if (run_stats.empty()) {  // only schemas and channels: nothing for read()
      run.reset();
      return;
    }
    run->start_time = std::numeric_limits<std::uint64_t>::max();
    for (const auto& [channel, s] : run_stats) {
      run->channels.push_back(channel);
      run->start_time = std::min(run->start_time, s.first);
      stats_[channel].add(s);
    }
    sources_.push_back(std::move(*run));
    run.reset();
    run_stats.clear();
  };
  std::uint64_t pos = data_start_;
  for (;;) {
    if (pos == file_.size())
      throw InputError(
          fmt::format("{}: ends at offset {} without a Data End record (truncated)", file_.name(), pos));
    const RecordHeader r = record_at(file_, pos, file_.size());
    if (r.op == kDataEnd || r.op == kFooter) break;
    const bool in_run = r.op == kSchema || r.op == kChannel || r.op == kMessage;
    if (run && (!in_run || run->length + kRecordHeader + r.length > kRunLimit)) end_run();
    if (r.op == kSchema || r.op == kChannel) {
      const std::vector<std::uint8_t> content = file_.read(r.content(), r.length);
      Cursor c(content, prefix, r.offset);
      std::uint16_t id = 0;
      if (r.op == kSchema) {
        Schema s = parse_schema(c, id);
        add_schema(id, std::move(s), c);
      } else {
        Channel ch = parse_channel(c, id);
        add_channel(id, std::move(ch), c);
      }
    } else if (r.op == kMessage) {
      // Only the fixed fields: the data is read again by read().
      const std::vector<std::uint8_t> fields = file_.read(r.content(), std::min(r.length, kMessageFields));
      Cursor c(fields, prefix, r.offset);
      const std::uint16_t channel = c.u16();
      c.u32();
      const std::uint64_t log_time = c.u64();
      c.u64();
      if (!channels_.contains(channel)) c.fail(fmt::format("message on undefined channel {}", channel));
      run_stats[channel].add(log_time);
    } else if (r.op == kChunk) {
      Source source;
      source.offset = r.offset;
      source.length = kRecordHeader + r.length;
      source.chunk = true;
      count_chunk(r, source);
      sources_.push_back(std::move(source));
    }
    if (in_run) {
      if (!run) run = Source{r.offset, 0, false, 0, {}};
      run->length += kRecordHeader + r.length;
    }
    pos = r.end();
  }
  end_run();
}

void McapLog::build_topics() {
  std::map<std::string, std::vector<std::uint16_t>> by_name;  // a topic may have several publishers
  for (const auto& [id, ch] : channels_) by_name[ch.topic].push_back(id);
  for (const auto& [name, ids] : by_name) {
    TopicInfo topic;
    topic.name = name;
    ChannelStats total;
    for (const std::uint16_t id : ids) {
      const Channel& ch = channels_.at(id);
      std::string type;
      if (ch.schema_id != 0) {
        const auto schema = schemas_.find(ch.schema_id);
        if (schema == schemas_.end())
          throw InputError(
              fmt::format("{}: channel {} ({}) refers to schema {}, which the file does not define",
                          file_.name(), id, ch.topic, ch.schema_id));
        type = ros1_type_name(schema->second.name);
      }
      // Only ROS 1 and CDR are decoded; other encodings (json, protobuf) are listed with their schema name.
      const Serialization serialization =
          ch.message_encoding == "ros1" ? Serialization::kRos1 : Serialization::kCdr;
      if (id == ids.front()) {
        topic.type = type;
        topic.serialization = serialization;
      } else if (type != topic.type || serialization != topic.serialization) {
        throw InputError(fmt::format("{}: topic {} has channels of different types ('{}' {}, '{}' {})",
                                     file_.name(), name, topic.type,
                                     channels_.at(ids.front()).message_encoding, type, ch.message_encoding));
      }
      const auto s = stats_.find(id);
      if (s != stats_.end()) total.add(s->second);
      channel_topic_[id] = topics_.size();
    }
    topic.count = static_cast<std::size_t>(total.count);
    if (total.count > 0) {
      topic.first_stamp = seconds(total.first);
      topic.last_stamp = seconds(total.last);
    }
    topics_.push_back(std::move(topic));
  }
}

// Reads a source and lists its messages of the wanted topics, stably sorted by log time.
std::unique_ptr<McapLog::OpenSource> McapLog::open_source(const Source& source,
                                                          const std::vector<bool>& wanted) const {
  auto open = std::make_unique<OpenSource>();
  open->offset = source.offset;
  std::string prefix;
  if (source.chunk) {
    const RecordHeader r = chunk_at(source.offset, source.length);
    const std::string where = chunk_where(source.offset);
    open->data = load_chunk(file_, r, where);
    prefix = where + ": record at byte ";
  } else {
    open->data.content = file_.read(source.offset, source.length);
    open->data.records = open->data.content;
    prefix = fmt::format("{}: record at offset {} + ", file_.name(), source.offset);
  }
  walk_records(
      open->data.records, prefix, [](std::uint16_t, Schema, const Cursor&) {},
      [](std::uint16_t, Channel, const Cursor&) {},
      [&](const MessageRef& m, const Cursor& c) {
        const auto topic = channel_topic_.find(m.channel);
        if (topic == channel_topic_.end()) c.fail(fmt::format("message on undefined channel {}", m.channel));
        if (m.log_time < source.start_time)
          c.fail(fmt::format("log time {} is before the chunk's start time {} (corrupt index)", m.log_time,
                             source.start_time));
        if (wanted[topic->second]) open->messages.push_back(m);
      });
  std::stable_sort(open->messages.begin(), open->messages.end(),
                   [](const MessageRef& a, const MessageRef& b) { return a.log_time < b.log_time; });
  return open;
}

void McapLog::read(const std::vector<std::string>& topics,
                   const std::function<void(const Message&)>& on_message) const {
  std::vector<bool> wanted(topics_.size(), topics.empty());
  for (const std::string& name : topics) {
    const auto it = std::lower_bound(topics_.begin(), topics_.end(), name,
                                     [](const TopicInfo& t, const std::string& n) { return t.name < n; });
    if (it != topics_.end() && it->name == name)
      wanted[static_cast<std::size_t>(it - topics_.begin())] = true;
  }
  const auto relevant = [&](const Source& s) {
    return std::any_of(s.channels.begin(), s.channels.end(),
                       [&](std::uint16_t ch) { return wanted[channel_topic_.at(ch)]; });
  };

  // k-way merge: a source is opened once the earliest pending message is not before its start time, so
  // only the sources overlapping in time are in memory together. Ties go to the earlier source in the file.
  struct Head {
    std::uint64_t log_time;
    std::uint64_t offset;
    OpenSource* source;
    bool operator>(const Head& o) const {
      return log_time != o.log_time ? log_time > o.log_time : offset > o.offset;
    }
  };
  std::priority_queue<Head, std::vector<Head>, std::greater<>> heads;
  std::vector<std::unique_ptr<OpenSource>> open;
  std::size_t next = 0;
  for (;;) {
    while (next < sources_.size() && (heads.empty() || sources_[next].start_time <= heads.top().log_time)) {
      const Source& s = sources_[next++];
      if (!relevant(s)) continue;
      std::unique_ptr<OpenSource> o = open_source(s, wanted);
      if (o->messages.empty()) continue;
      heads.push({o->messages.front().log_time, o->offset, o.get()});
      open.push_back(std::move(o));
    }
    if (heads.empty()) break;
    const Head h = heads.top();
    heads.pop();
    OpenSource& o = *h.source;
    const MessageRef& m = o.messages[o.next++];
    Message message;
    message.topic = &topics_[channel_topic_.at(m.channel)];
    message.stamp = seconds(m.log_time);
    message.data = o.data.records.subspan(m.data_offset, m.data_size);
    on_message(message);
    if (o.next < o.messages.size()) {
      heads.push({o.messages[o.next].log_time, o.offset, &o});
    } else {  // done with it: free its memory
      std::erase_if(open, [&](const std::unique_ptr<OpenSource>& p) { return p.get() == &o; });
    }
  }
}

}  // namespace

std::unique_ptr<MessageLog> open_mcap(const std::filesystem::path& file) {
  return std::make_unique<McapLog>(file);
}

}  // namespace perennial::sensor::recording
