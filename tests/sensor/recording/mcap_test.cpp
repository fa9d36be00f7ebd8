// MCAP files: the real rosbag2 recordings of the shared data (topics, types, counts), round trips through
// create_mcap() with each compression (through the summary and, with the summary cut off, by scanning),
// hand-built files with overlapping chunks and messages outside chunks, and bad input (truncated,
// corrupted, empty, renamed): always an InputError, never a crash.
#include "perennial/sensor/recording/mcap.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/message_log.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"
#include "recording_test_dir.hpp"

namespace perennial::sensor::recording {
namespace {

namespace fs = std::filesystem;

const fs::path kContainers = fs::path(PERENNIAL_SHARED_DATA_DIR) / "rosbag2" / "containers";

#define SKIP_WITHOUT(file) \
  if (!fs::exists(file)) GTEST_SKIP() << (file).string() << " is absent (shared data not installed)"

using perennial::sensor::recording::testing::TempDir;

std::vector<std::uint8_t> read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const fs::path& file, std::span<const std::uint8_t> bytes) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

struct Read {
  std::string topic;
  double stamp = 0.0;
  std::vector<std::uint8_t> data;
  bool operator==(const Read&) const = default;
};

std::vector<Read> read_all(const MessageLog& log, const std::vector<std::string>& topics = {}) {
  std::vector<Read> out;
  log.read(topics, [&](const Message& m) {
    out.push_back({m.topic->name, m.stamp, {m.data.begin(), m.data.end()}});
  });
  return out;
}

const TopicInfo& topic(const MessageLog& log, const std::string& name) {
  for (const TopicInfo& t : log.topics())
    if (t.name == name) return t;
  throw std::runtime_error("no topic " + name);
}

std::vector<std::string> names(const MessageLog& log) {
  std::vector<std::string> out;
  for (const TopicInfo& t : log.topics()) out.push_back(t.name);
  return out;
}

// ---------------------------------------------------------------------------------------------------------
// Real recordings (ros2 bag record, zstd chunks). The counts are those of the files' Statistics records and
// of the sqlite3 twin (`SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id`).

TEST(McapRealFiles, TalkerListsItsTopicsAndReadsTheirMessagesInOrder) {
  const fs::path file = kContainers / "talker.mcap";
  SKIP_WITHOUT(file);
  const auto log = open_message_log(file);
  EXPECT_EQ(log->format(), "MCAP");
  EXPECT_EQ(names(*log), (std::vector<std::string>{"/parameter_events", "/rosout", "/topic"}));
  EXPECT_EQ(topic(*log, "/topic").type, "std_msgs/String");
  EXPECT_EQ(topic(*log, "/rosout").type, "rcl_interfaces/Log");
  EXPECT_EQ(topic(*log, "/parameter_events").type, "rcl_interfaces/ParameterEvent");
  EXPECT_EQ(topic(*log, "/topic").count, 10u);
  EXPECT_EQ(topic(*log, "/rosout").count, 10u);
  EXPECT_EQ(topic(*log, "/parameter_events").count, 0u);
  for (const TopicInfo& t : log->topics()) EXPECT_EQ(t.serialization, Serialization::kCdr) << t.name;
  // Chunk index: messages from 1585866235.112411371 to 1585866239.643508139 (ns).
  EXPECT_NEAR(topic(*log, "/rosout").first_stamp, 1585866235.112411371, 1e-6);
  EXPECT_NEAR(topic(*log, "/topic").last_stamp, 1585866239.643508139, 1e-6);

  const std::vector<Read> all = read_all(*log);
  ASSERT_EQ(all.size(), 20u);
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].stamp, all[i].stamp);
  const std::vector<Read> topic_only = read_all(*log, {"/topic"});
  ASSERT_EQ(topic_only.size(), 10u);
  // std_msgs/String in CDR: encapsulation header (little-endian), length with the NUL, the text.
  for (std::size_t i = 0; i < topic_only.size(); ++i) {
    std::vector<std::uint8_t> expected = {0x00, 0x01, 0x00, 0x00, 0x10, 0x00, 0x00, 0x00};
    const std::string text = "Hello, world! " + std::to_string(i);
    expected.insert(expected.end(), text.begin(), text.end());
    expected.push_back(0);
    EXPECT_EQ(topic_only[i].data, expected) << i;
  }
  EXPECT_NEAR(topic_only.front().stamp, 1585866235.112609148, 1e-6);
  EXPECT_NEAR(topic_only.back().stamp, 1585866239.643508196, 1e-6);
}

TEST(McapRealFiles, TopicsAndServicesAgreesWithItsSqliteTwin) {
  const fs::path mcap = kContainers / "topics_and_services.mcap";
  const fs::path db3 = kContainers / "topics_and_services.db3";
  SKIP_WITHOUT(mcap);
  SKIP_WITHOUT(db3);
  const auto a = open_message_log(mcap);
  const auto b = open_message_log(db3);
  const std::vector<std::string> expected = {"/add_two_ints/_service_event", "/add_two_ints2/_service_event",
                                             "/events/write_split", "/parameter_events", "/rosout"};
  EXPECT_EQ(names(*a), expected);
  EXPECT_EQ(names(*b), expected);
  for (const auto* log : {a.get(), b.get()}) {
    EXPECT_EQ(topic(*log, "/parameter_events").count, 7u);
    EXPECT_EQ(topic(*log, "/add_two_ints/_service_event").count, 6u);
    EXPECT_EQ(topic(*log, "/add_two_ints2/_service_event").count, 0u);
    EXPECT_EQ(topic(*log, "/events/write_split").count, 0u);
    EXPECT_EQ(topic(*log, "/rosout").count, 0u);
    EXPECT_EQ(topic(*log, "/parameter_events").type, "rcl_interfaces/ParameterEvent");
    EXPECT_EQ(topic(*log, "/events/write_split").type, "rosbag2_interfaces/WriteSplitEvent");
    EXPECT_EQ(topic(*log, "/rosout").type, "rcl_interfaces/Log");
    // A service event is not "pkg/msg/Type": it keeps whatever spelling ros1_type_name gives it.
    EXPECT_EQ(topic(*log, "/add_two_ints/_service_event").type,
              ros1_type_name("example_interfaces/srv/AddTwoInts_Event"));
  }
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(a->topics()[i].type, b->topics()[i].type);
    EXPECT_EQ(a->topics()[i].count, b->topics()[i].count);
  }
  const std::vector<Read> ra = read_all(*a);
  const std::vector<Read> rb = read_all(*b);
  ASSERT_EQ(ra.size(), 13u);
  ASSERT_EQ(rb.size(), 13u);
  std::size_t bytes_a = 0, bytes_b = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    bytes_a += ra[i].data.size();
    bytes_b += rb[i].data.size();
    if (i > 0) {
      EXPECT_LE(ra[i - 1].stamp, ra[i].stamp);
    }
  }
  EXPECT_EQ(bytes_a, bytes_b);  // two recordings of the same session: same messages, other times
}

TEST(McapRealFiles, WithoutItsSummaryTheFileIsScanned) {
  const fs::path file = kContainers / "talker.mcap";
  SKIP_WITHOUT(file);
  TempDir dir;
  const std::vector<std::uint8_t> bytes = read_bytes(file);
  // Footer: summary_start right after its opcode and length; the Data End record ends there.
  const std::size_t footer = bytes.size() - 8 - 29;
  std::uint64_t summary_start = 0;
  for (int i = 7; i >= 0; --i)
    summary_start = (summary_start << 8) | bytes[footer + 9 + static_cast<std::size_t>(i)];
  ASSERT_GT(summary_start, 0u);
  write_bytes(dir / "cut.mcap", std::span(bytes).first(summary_start));
  const auto whole = open_mcap(file);
  const auto cut = open_mcap(dir / "cut.mcap");
  EXPECT_EQ(read_all(*cut), read_all(*whole));
  EXPECT_EQ(topic(*cut, "/topic").count, 10u);
}

// ---------------------------------------------------------------------------------------------------------
// Round trips through create_mcap().

std::vector<std::uint8_t> payload(std::size_t size, unsigned seed) {
  std::vector<std::uint8_t> d(size);
  std::mt19937 rng(seed);
  // Half random (incompressible), half a ramp, so compression has something to do.
  for (std::size_t i = 0; i < size; ++i)
    d[i] = i < size / 2 ? static_cast<std::uint8_t>(rng()) : static_cast<std::uint8_t>(i / 7);
  return d;
}

// Two topics, ~3.3 MB of clouds so there are several chunks, shared stamps to check the storage order.
std::vector<Read> write_sample(const fs::path& file, McapCompression compression) {
  std::vector<Read> written;
  const auto writer = create_mcap(file, compression);
  EXPECT_EQ(writer->serialization(), Serialization::kCdr);
  const std::size_t cloud = writer->add_topic({"/points", "sensor_msgs/PointCloud2"});
  const std::size_t odom = writer->add_topic({"/odom", "nav_msgs/Odometry"});
  EXPECT_EQ(writer->add_topic({"/points", "sensor_msgs/PointCloud2"}), cloud);
  const double t0 = 1700000000.123456789;
  for (unsigned i = 0; i < 30; ++i) {
    const double t = t0 + 0.1 * i;
    written.push_back({"/points", t, payload(110'000 + i, i)});
    writer->write(cloud, t, written.back().data);
    for (unsigned k = 0; k < 3; ++k) {
      const double to = k == 0 ? t : t + 0.02 * k;  // the first at the cloud's very stamp
      written.push_back({"/odom", to, payload(96 + k, 1000 + 3 * i + k)});
      writer->write(odom, to, written.back().data);
    }
  }
  writer->close();
  return written;
}

class McapRoundTrip : public ::testing::TestWithParam<McapCompression> {};

TEST_P(McapRoundTrip, SameBytesStampsAndOrder) {
  TempDir dir;
  const fs::path file = dir / "sample.mcap";
  const std::vector<Read> written = write_sample(file, GetParam());
  ASSERT_TRUE(fs::exists(file));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
      << "the temporary file is gone";

  const auto log = open_message_log(file);
  ASSERT_EQ(names(*log), (std::vector<std::string>{"/odom", "/points"}));
  EXPECT_EQ(topic(*log, "/points").type, "sensor_msgs/PointCloud2");
  EXPECT_EQ(topic(*log, "/odom").type, "nav_msgs/Odometry");
  EXPECT_EQ(topic(*log, "/points").count, 30u);
  EXPECT_EQ(topic(*log, "/odom").count, 90u);
  EXPECT_EQ(topic(*log, "/points").serialization, Serialization::kCdr);
  EXPECT_DOUBLE_EQ(topic(*log, "/points").first_stamp, written.front().stamp);
  EXPECT_DOUBLE_EQ(topic(*log, "/odom").last_stamp, written.back().stamp);

  const std::vector<Read> back = read_all(*log);
  ASSERT_EQ(back.size(), written.size());
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_EQ(back[i].topic, written[i].topic) << i;
    EXPECT_DOUBLE_EQ(back[i].stamp, written[i].stamp) << i;
    EXPECT_EQ(back[i].data, written[i].data) << i;
  }
  std::vector<Read> odom;
  for (const Read& r : written)
    if (r.topic == "/odom") odom.push_back(r);
  EXPECT_EQ(read_all(*log, {"/odom", "/not_there"}), odom);

  // Without the summary (cut after the Data End record) the data section is scanned: same messages.
  const std::vector<std::uint8_t> bytes = read_bytes(file);
  std::uint64_t summary_start = 0;
  const std::size_t footer = bytes.size() - 8 - 29;
  for (int i = 7; i >= 0; --i)
    summary_start = (summary_start << 8) | bytes[footer + 9 + static_cast<std::size_t>(i)];
  write_bytes(dir / "cut.mcap", std::span(bytes).first(summary_start));
  const auto cut = open_mcap(dir / "cut.mcap");
  EXPECT_EQ(read_all(*cut), back);
  EXPECT_EQ(topic(*cut, "/odom").count, 90u);
  EXPECT_DOUBLE_EQ(topic(*cut, "/odom").first_stamp, topic(*log, "/odom").first_stamp);
}

TEST_P(McapRoundTrip, SeveralChunksEachIndexed) {
  TempDir dir;
  const fs::path file = dir / "sample.mcap";
  write_sample(file, GetParam());
  // The Statistics record counts chunks (opcode 0x0B in the summary): find it through the summary offsets.
  const std::vector<std::uint8_t> b = read_bytes(file);
  const auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = (v << 8) | b[at + static_cast<std::size_t>(i)];
    return v;
  };
  const std::size_t footer = b.size() - 8 - 29;
  std::size_t pos = u64(footer + 9 + 8);  // summary_offset_start
  std::uint32_t chunks = 0;
  for (; pos < footer; pos += 9 + 17) {
    ASSERT_EQ(b[pos], 0x0E);
    if (b[pos + 9] != 0x0B) continue;
    const std::size_t stats = u64(pos + 10) + 9;
    chunks = static_cast<std::uint32_t>(b[stats + 22] | (b[stats + 23] << 8) | (b[stats + 24] << 16) |
                                        (static_cast<std::uint32_t>(b[stats + 25]) << 24));
  }
  EXPECT_GE(chunks, 3u);  // 3.3 MB in ~1 MiB chunks
}

INSTANTIATE_TEST_SUITE_P(Compressions, McapRoundTrip,
                         ::testing::Values(McapCompression::kNone, McapCompression::kLz4,
                                           McapCompression::kZstd),
                         [](const auto& p) {
                           return p.param == McapCompression::kNone  ? std::string("none")
                                  : p.param == McapCompression::kLz4 ? std::string("lz4")
                                                                     : std::string("zstd");
                         });

TEST(McapWriter, RejectsUnknownTypesAndTimeGoingBack) {
  TempDir dir;
  const auto writer = create_mcap(dir / "x.mcap");
  EXPECT_THROW(writer->add_topic({"/x", "no_msgs/Nothing"}), OptionsError);
  const std::size_t id = writer->add_topic({"/odom", "nav_msgs/Odometry"});
  EXPECT_THROW(writer->add_topic({"/odom", "sensor_msgs/PointCloud2"}), OptionsError);
  const std::vector<std::uint8_t> data(10, 1);
  writer->write(id, 100.0, data);
  EXPECT_THROW(writer->write(id, 99.0, data), InputError);
  EXPECT_THROW(writer->write(id, std::nan(""), data), InputError);
  writer->close();
  EXPECT_EQ(open_mcap(dir / "x.mcap")->topics().front().count, 1u);
}

TEST(McapWriter, CompleteWhenDestroyedRemovedWhenAnExceptionUnwinds) {
  TempDir dir;
  const std::vector<std::uint8_t> data(10, 1);
  {
    const auto writer = create_mcap(dir / "kept.mcap", McapCompression::kLz4);
    writer->write(writer->add_topic({"/odom", "nav_msgs/Odometry"}), 5.0, data);
  }
  EXPECT_EQ(read_all(*open_mcap(dir / "kept.mcap")).size(), 1u);
  try {
    const auto writer = create_mcap(dir / "dropped.mcap");
    writer->write(writer->add_topic({"/odom", "nav_msgs/Odometry"}), 5.0, data);
    throw std::runtime_error("conversion failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(dir / "dropped.mcap"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

// ---------------------------------------------------------------------------------------------------------
// Hand-built files: what perennial's writer never produces but other writers may.

struct Builder {
  std::vector<std::uint8_t> b;
  static void le(std::vector<std::uint8_t>& out, std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  static void str(std::vector<std::uint8_t>& out, const std::string& s) {
    le(out, s.size(), 4);
    out.insert(out.end(), s.begin(), s.end());
  }
  static std::vector<std::uint8_t> record(std::uint8_t op, const std::vector<std::uint8_t>& content) {
    std::vector<std::uint8_t> r{op};
    le(r, content.size(), 8);
    r.insert(r.end(), content.begin(), content.end());
    return r;
  }
  static std::vector<std::uint8_t> schema() {
    std::vector<std::uint8_t> c;
    le(c, 1, 2);
    str(c, "nav_msgs/msg/Odometry");
    str(c, "ros2msg");
    str(c, "");
    return record(0x03, c);
  }
  static std::vector<std::uint8_t> channel(std::uint16_t id, const std::string& topic,
                                           const std::string& encoding) {
    std::vector<std::uint8_t> c;
    le(c, id, 2);
    le(c, 1, 2);
    str(c, topic);
    str(c, encoding);
    le(c, 0, 4);
    return record(0x04, c);
  }
  static std::vector<std::uint8_t> message(std::uint16_t channel, std::uint64_t t, std::uint8_t tag) {
    std::vector<std::uint8_t> c;
    le(c, channel, 2);
    le(c, 0, 4);
    le(c, t, 8);
    le(c, t, 8);
    c.push_back(tag);
    return record(0x05, c);
  }
  // An uncompressed chunk (CRC 0: not computed) whose header claims [start, end].
  static std::vector<std::uint8_t> chunk(const std::vector<std::uint8_t>& records, std::uint64_t start,
                                         std::uint64_t end) {
    std::vector<std::uint8_t> c;
    le(c, start, 8);
    le(c, end, 8);
    le(c, records.size(), 8);
    le(c, 0, 4);
    str(c, "");
    le(c, records.size(), 8);
    c.insert(c.end(), records.begin(), records.end());
    return record(0x06, c);
  }
  void add(const std::vector<std::uint8_t>& r) { b.insert(b.end(), r.begin(), r.end()); }
};

// Header, two chunks overlapping in time (tags = order of their log times, 30 in both), and, outside the
// chunks, a message at 25; then Data End and, when asked, a summary with the channel and two chunk indexes
// without message indexes.
std::vector<std::uint8_t> overlapping_file(bool loose, bool summary) {
  Builder f;
  f.b = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  std::vector<std::uint8_t> header;
  Builder::str(header, "ros2");
  Builder::str(header, "test");
  f.add(Builder::record(0x01, header));
  std::vector<std::uint8_t> a = Builder::schema();
  for (const auto& r : {Builder::channel(1, "/odom", "cdr"), Builder::message(1, 10, 0),
                        Builder::message(1, 50, 7), Builder::message(1, 30, 4)})
    a.insert(a.end(), r.begin(), r.end());
  std::vector<std::uint8_t> b;
  for (const auto& r : {Builder::message(1, 40, 6), Builder::message(1, 20, 1), Builder::message(1, 30, 5)})
    b.insert(b.end(), r.begin(), r.end());
  const std::uint64_t a_at = f.b.size();
  const std::vector<std::uint8_t> chunk_a = Builder::chunk(a, 10, 50);
  f.add(chunk_a);
  if (loose) f.add(Builder::message(1, 25, 2));
  const std::uint64_t b_at = f.b.size();
  const std::vector<std::uint8_t> chunk_b = Builder::chunk(b, 20, 40);
  f.add(chunk_b);
  std::vector<std::uint8_t> data_end;
  Builder::le(data_end, 0, 4);
  f.add(Builder::record(0x0F, data_end));
  std::uint64_t summary_start = 0;
  if (summary) {
    summary_start = f.b.size();
    f.add(Builder::schema());
    f.add(Builder::channel(1, "/odom", "cdr"));
    for (const auto& [at, chunk, start, end] :
         {std::tuple{a_at, &chunk_a, 10, 50}, std::tuple{b_at, &chunk_b, 20, 40}}) {
      std::vector<std::uint8_t> c;
      Builder::le(c, static_cast<std::uint64_t>(start), 8);
      Builder::le(c, static_cast<std::uint64_t>(end), 8);
      Builder::le(c, at, 8);
      Builder::le(c, chunk->size(), 8);
      Builder::le(c, 0, 4);  // no message indexes
      Builder::le(c, 0, 8);
      Builder::str(c, "");
      Builder::le(c, chunk->size() - 9 - 40, 8);
      Builder::le(c, chunk->size() - 9 - 40, 8);
      f.add(Builder::record(0x08, c));
    }
  }
  std::vector<std::uint8_t> footer;
  Builder::le(footer, summary_start, 8);
  Builder::le(footer, 0, 8);
  Builder::le(footer, 0, 4);
  f.add(Builder::record(0x02, footer));
  f.add({0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'});
  return f.b;
}

std::vector<int> tags(const MessageLog& log) {
  std::vector<int> out;
  log.read({}, [&](const Message& m) { out.push_back(m.data.empty() ? -1 : m.data[0]); });
  return out;
}

TEST(McapHandBuilt, OverlappingChunksAreMergedByLogTimeTiesInFileOrder) {
  TempDir dir;
  write_bytes(dir / "scan.mcap", overlapping_file(true, false));
  const auto scanned = open_mcap(dir / "scan.mcap");
  EXPECT_EQ(tags(*scanned), (std::vector<int>{0, 1, 2, 4, 5, 6, 7}));
  EXPECT_EQ(scanned->topics().front().count, 7u);
  EXPECT_DOUBLE_EQ(scanned->topics().front().first_stamp, 10e-9);
  EXPECT_DOUBLE_EQ(scanned->topics().front().last_stamp, 50e-9);

  // Through the summary the message outside the chunks is not indexed, as the specification says.
  write_bytes(dir / "indexed.mcap", overlapping_file(false, true));
  const auto indexed = open_mcap(dir / "indexed.mcap");
  EXPECT_EQ(tags(*indexed), (std::vector<int>{0, 1, 4, 5, 6, 7}));
  EXPECT_EQ(indexed->topics().front().count, 6u);
  EXPECT_EQ(indexed->topics().front().type, "nav_msgs/Odometry");
}

TEST(McapHandBuilt, Ros1EncodedChannelIsRos1) {
  Builder f;
  f.b = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  std::vector<std::uint8_t> header;
  Builder::str(header, "ros1");
  Builder::str(header, "test");
  f.add(Builder::record(0x01, header));
  f.add(Builder::schema());
  f.add(Builder::channel(3, "/odom", "ros1"));
  f.add(Builder::message(3, 5, 9));
  f.add(Builder::record(0x0F, {0, 0, 0, 0}));
  TempDir dir;
  write_bytes(dir / "ros1.mcap", f.b);  // no footer: ends after Data End
  const auto log = open_mcap(dir / "ros1.mcap");
  ASSERT_EQ(log->topics().size(), 1u);
  EXPECT_EQ(log->topics().front().serialization, Serialization::kRos1);
  EXPECT_EQ(tags(*log), std::vector<int>{9});
}

// ---------------------------------------------------------------------------------------------------------
// Bad input.

// Opens and reads everything; the InputError message when that fails, "" when it works.
std::string open_and_read(const fs::path& file) {
  try {
    const auto log = open_message_log(file);
    read_all(*log);
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(McapBadInput, EmptyWrongMagicAndRenamedFiles) {
  TempDir dir;
  write_bytes(dir / "empty.mcap", {});
  EXPECT_NE(open_and_read(dir / "empty.mcap").find("empty"), std::string::npos);
  EXPECT_THROW(open_mcap(dir / "empty.mcap"), InputError);
  const std::vector<std::uint8_t> junk(100, 'x');
  write_bytes(dir / "junk.mcap", junk);
  EXPECT_NE(open_and_read(dir / "junk.mcap").find("junk.mcap"), std::string::npos);
  EXPECT_THROW(open_mcap(dir / "junk.mcap"), InputError);

  write_sample(dir / "sample.mcap", McapCompression::kZstd);
  fs::copy_file(dir / "sample.mcap", dir / "sample.bag");
  fs::copy_file(dir / "sample.mcap", dir / "sample.txt");
  const std::string as_bag = open_and_read(dir / "sample.bag");
  EXPECT_NE(as_bag.find("MCAP"), std::string::npos) << as_bag;
  const std::string as_txt = open_and_read(dir / "sample.txt");
  EXPECT_NE(as_txt.find(".mcap or a rosbag2 folder"), std::string::npos) << as_txt;
  EXPECT_NE(open_and_read(dir / "missing.mcap").find("no such file"), std::string::npos);
}

TEST(McapBadInput, TruncatedFilesFailInTheDataSectionAndAreScannedPastIt) {
  TempDir dir;
  const fs::path file = dir / "sample.mcap";
  const std::vector<Read> written = write_sample(file, McapCompression::kLz4);
  const std::vector<std::uint8_t> bytes = read_bytes(file);
  std::uint64_t summary_start = 0;
  const std::size_t footer = bytes.size() - 8 - 29;
  for (int i = 7; i >= 0; --i)
    summary_start = (summary_start << 8) | bytes[footer + 9 + static_cast<std::size_t>(i)];
  std::mt19937 rng(7);
  std::vector<std::size_t> cuts = {1,
                                   7,
                                   8,
                                   9,
                                   16,
                                   30,
                                   summary_start - 13,
                                   summary_start - 1,
                                   summary_start,
                                   summary_start + 5,
                                   bytes.size() - 8,
                                   bytes.size() - 1};
  for (int i = 0; i < 40; ++i) cuts.push_back(rng() % bytes.size());
  for (const std::size_t cut : cuts) {
    const fs::path cut_file = dir / "cut.mcap";
    write_bytes(cut_file, std::span(bytes).first(cut));
    const std::string error = open_and_read(cut_file);
    if (cut < summary_start) {
      EXPECT_NE(error, "") << "cut at " << cut;
    } else {
      EXPECT_EQ(error, "") << "cut at " << cut;  // the whole data section is there
      if (error.empty()) {
        EXPECT_EQ(read_all(*open_mcap(cut_file)).size(), written.size()) << cut;
      }
    }
  }
}

TEST(McapBadInput, CorruptedChunksGiveAnInputError) {
  TempDir dir;
  for (const McapCompression c : {McapCompression::kNone, McapCompression::kLz4, McapCompression::kZstd}) {
    const fs::path file = dir / "sample.mcap";
    write_sample(file, c);
    std::vector<std::uint8_t> bytes = read_bytes(file);
    // The first chunk record follows the magic, the header and the schema and channel records; flip
    // bytes in the middle of its records.
    std::size_t pos = 8;
    while (bytes[pos] != 0x06) {
      std::uint64_t length = 0;
      for (int i = 8; i >= 1; --i) length = (length << 8) | bytes[pos + static_cast<std::size_t>(i)];
      pos += 9 + length;
    }
    std::vector<std::uint8_t> corrupt = bytes;
    for (std::size_t k = 0; k < 16; ++k) corrupt[pos + 5000 + 37 * k] ^= 0x5A;
    write_bytes(dir / "corrupt.mcap", corrupt);
    const std::string error = open_and_read(dir / "corrupt.mcap");
    EXPECT_NE(error.find("chunk at offset"), std::string::npos) << error;

    // A chunk length that runs past the end of the file.
    corrupt = bytes;
    corrupt[pos + 8] = 0x7F;
    write_bytes(dir / "corrupt.mcap", corrupt);
    EXPECT_NE(open_and_read(dir / "corrupt.mcap"), "");
  }
}

TEST(McapBadInput, RandomByteFlipsNeverCrash) {
  TempDir dir;
  const fs::path file = dir / "sample.mcap";
  write_sample(file, McapCompression::kZstd);
  const std::vector<std::uint8_t> bytes = read_bytes(file);
  std::mt19937 rng(42);
  int failures = 0;
  for (int trial = 0; trial < 120; ++trial) {
    std::vector<std::uint8_t> corrupt = bytes;
    // Aim at the structure too: the small head and the summary matter as much as the bulky chunks.
    for (int k = 0; k < 4; ++k) {
      const std::size_t region = rng() % 3;
      const std::size_t at = region == 0   ? rng() % 400
                             : region == 1 ? bytes.size() - 1 - rng() % 1500
                                           : rng() % bytes.size();
      corrupt[at] = static_cast<std::uint8_t>(rng());
    }
    write_bytes(dir / "flipped.mcap", corrupt);
    if (!open_and_read(dir / "flipped.mcap").empty()) ++failures;
  }
  EXPECT_GT(failures, 0);
}

}  // namespace
}  // namespace perennial::sensor::recording
