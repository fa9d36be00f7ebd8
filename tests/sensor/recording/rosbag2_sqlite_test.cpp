// rosbag2 bags: the real sqlite3 recordings of the shared data (topics, types, counts, stamps, bytes; opened
// without writing anything beside them), databases and bag folders made here (order of ties, topic
// selection, split bags, per-message zstd, MCAP storage) and bad input, always an InputError.
#include "perennial/sensor/recording/rosbag2_sqlite.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>
#include <zstd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/message_log.hpp"
#include "recording_test_dir.hpp"

namespace perennial::sensor::recording {
namespace {

namespace fs = std::filesystem;

const fs::path kRosbag2 = fs::path(PERENNIAL_SHARED_DATA_DIR) / "rosbag2";

#define SKIP_WITHOUT(file) \
  if (!fs::exists(file)) GTEST_SKIP() << (file).string() << " is absent (shared data not installed)"

using perennial::sensor::recording::testing::TempDir;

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

std::set<std::string> listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

double seconds(std::int64_t ns) {
  return static_cast<double>(ns / 1'000'000'000) + 1e-9 * static_cast<double>(ns % 1'000'000'000);
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

// ---------------------------------------------------------------------------------------------------------
// Real recordings.

TEST(Rosbag2RealFiles, TopicsAndServicesDb3) {
  const fs::path db3 = kRosbag2 / "containers" / "topics_and_services.db3";
  SKIP_WITHOUT(db3);
  const std::set<std::string> before = listing(db3.parent_path());
  {
    const auto log = open_message_log(db3);
    EXPECT_EQ(log->format(), "rosbag2 sqlite3");
    std::vector<std::string> names;
    for (const TopicInfo& t : log->topics()) names.push_back(t.name);
    EXPECT_EQ(names,
              (std::vector<std::string>{"/add_two_ints/_service_event", "/add_two_ints2/_service_event",
                                        "/events/write_split", "/parameter_events", "/rosout"}));
    // sqlite3 topics.db3: SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY 1
    const TopicInfo& events = topic(*log, "/parameter_events");
    EXPECT_EQ(events.count, 7u);
    EXPECT_EQ(events.type, "rcl_interfaces/ParameterEvent");
    EXPECT_EQ(events.serialization, Serialization::kCdr);
    EXPECT_DOUBLE_EQ(events.first_stamp, seconds(1697522387465250790));
    EXPECT_DOUBLE_EQ(events.last_stamp, seconds(1697522387471864847));
    const TopicInfo& service = topic(*log, "/add_two_ints/_service_event");
    EXPECT_EQ(service.count, 6u);
    EXPECT_DOUBLE_EQ(service.first_stamp, seconds(1697522387973160348));
    EXPECT_DOUBLE_EQ(service.last_stamp, seconds(1697522388973342699));
    EXPECT_EQ(topic(*log, "/rosout").count, 0u);
    EXPECT_EQ(topic(*log, "/rosout").type, "rcl_interfaces/Log");
    EXPECT_EQ(topic(*log, "/rosout").first_stamp, 0.0);
    EXPECT_EQ(topic(*log, "/events/write_split").type, "rosbag2_interfaces/WriteSplitEvent");

    const std::vector<Read> all = read_all(*log);
    ASSERT_EQ(all.size(), 13u);
    for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].stamp, all[i].stamp) << i;
    EXPECT_EQ(all.front().topic, "/parameter_events");
    EXPECT_DOUBLE_EQ(all.front().stamp, events.first_stamp);
    EXPECT_EQ(read_all(*log, {"/add_two_ints/_service_event"}).size(), 6u);
    EXPECT_TRUE(read_all(*log, {"/rosout"}).empty());
  }
  // Read-only and immutable: no journal, WAL or lock file appears beside the bag (root ignores the share's
  // missing write permission, so only this shows it).
  EXPECT_EQ(listing(db3.parent_path()), before);
}

TEST(Rosbag2RealFiles, NebulaVlp16FolderHoldsFourVelodyneScans) {
  const fs::path folder = kRosbag2 / "nebula_vlp16";
  SKIP_WITHOUT(folder / "metadata.yaml");
  const std::set<std::string> before = listing(folder);
  for (const fs::path& path : {folder, folder / "metadata.yaml", folder / "1673400471837873222_0.db3"}) {
    const auto log = open_message_log(path);
    EXPECT_EQ(log->format(), "rosbag2 sqlite3");
    ASSERT_EQ(log->topics().size(), 1u);
    const TopicInfo& t = log->topics().front();
    EXPECT_EQ(t.name, "/velodyne_packets");
    EXPECT_EQ(t.type, "velodyne_msgs/VelodyneScan");
    EXPECT_EQ(t.serialization, Serialization::kCdr);
    EXPECT_EQ(t.count, 4u);
    const std::vector<Read> scans = read_all(*log, {"/velodyne_packets"});
    ASSERT_EQ(scans.size(), 4u);
    const std::vector<std::int64_t> stamps = {1673400471837873222, 1673400471937957440, 1673400472038371929,
                                              1673400472138016708};
    const std::vector<std::size_t> sizes = {183648, 183648, 183648, 182432};
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_DOUBLE_EQ(scans[i].stamp, seconds(stamps[i])) << i;
      EXPECT_EQ(scans[i].data.size(), sizes[i]) << i;
      EXPECT_EQ(scans[i].data[0], 0x00);  // CDR little-endian encapsulation
      EXPECT_EQ(scans[i].data[1], 0x01);
    }
    EXPECT_DOUBLE_EQ(t.first_stamp, scans.front().stamp);
    EXPECT_DOUBLE_EQ(t.last_stamp, scans.back().stamp);
  }
  EXPECT_EQ(listing(folder), before);
}

// ---------------------------------------------------------------------------------------------------------
// Databases made here, with rosbag2's schema.

class Db {
 public:
  explicit Db(const fs::path& file) {
    EXPECT_EQ(sqlite3_open(file.c_str(), &db_), SQLITE_OK);
    exec(
        "CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
        "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL);"
        "CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT "
        "NULL, "
        "data BLOB NOT NULL);"
        "CREATE INDEX timestamp_idx ON messages (timestamp ASC);");
  }
  ~Db() { sqlite3_close(db_); }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const std::string& sql) {
    char* error = nullptr;
    EXPECT_EQ(sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error), SQLITE_OK) << (error ? error : "");
    sqlite3_free(error);
  }
  void topic(int id, const std::string& name, const std::string& type) {
    exec("INSERT INTO topics VALUES(" + std::to_string(id) + ",'" + name + "','" + type + "','cdr','')");
  }
  void message(int id, int topic_id, std::int64_t stamp, const std::vector<std::uint8_t>& data) {
    sqlite3_stmt* s = nullptr;
    ASSERT_EQ(sqlite3_prepare_v2(db_, "INSERT INTO messages VALUES(?,?,?,?)", -1, &s, nullptr), SQLITE_OK);
    sqlite3_bind_int(s, 1, id);
    sqlite3_bind_int(s, 2, topic_id);
    sqlite3_bind_int64(s, 3, stamp);
    if (data.empty())
      sqlite3_bind_zeroblob(s, 4, 0);  // a null pointer would bind NULL
    else
      sqlite3_bind_blob(s, 4, data.data(), static_cast<int>(data.size()), SQLITE_TRANSIENT);
    EXPECT_EQ(sqlite3_step(s), SQLITE_DONE);
    sqlite3_finalize(s);
  }

 private:
  sqlite3* db_ = nullptr;
};

std::vector<std::uint8_t> bytes(std::uint8_t tag, std::size_t size = 4) {
  return std::vector<std::uint8_t>(size, tag);
}

// Rows stored out of time order (stamps 100 us apart, which doubles of UNIX seconds resolve), two at the same
// stamp (storage order: by id), a topic without messages.
void make_db(const fs::path& file, std::int64_t t0 = 1'000'000'000'000'000'000) {
  Db db(file);
  db.topic(1, "/points", "sensor_msgs/msg/PointCloud2");
  db.topic(2, "/odom", "nav_msgs/msg/Odometry");
  db.topic(3, "/idle", "std_msgs/msg/String");
  db.message(1, 1, t0 + 300'000, bytes(3));
  db.message(2, 2, t0 + 100'000, bytes(1));
  db.message(3, 2, t0 + 300'000, bytes(4));
  db.message(4, 1, t0 + 200'000, bytes(2));
  db.message(5, 2, t0 + 400'000, bytes(5, 0));
}

std::vector<int> tags(const std::vector<Read>& reads) {
  std::vector<int> out;
  for (const Read& r : reads) out.push_back(r.data.empty() ? 0 : r.data[0]);
  return out;
}

TEST(Rosbag2Sqlite, RecordTimeOrderTiesByRowAndTopicSelection) {
  TempDir dir;
  make_db(dir / "bag.db3");
  const auto log = open_rosbag2_sqlite(dir / "bag.db3");
  ASSERT_EQ(log->topics().size(), 3u);
  EXPECT_EQ(log->topics()[0].name, "/idle");
  EXPECT_EQ(log->topics()[0].count, 0u);
  EXPECT_EQ(topic(*log, "/points").type, "sensor_msgs/PointCloud2");
  EXPECT_EQ(topic(*log, "/points").count, 2u);
  EXPECT_EQ(topic(*log, "/odom").count, 3u);
  EXPECT_DOUBLE_EQ(topic(*log, "/odom").last_stamp, 1e9 + 400e-6);
  const std::vector<Read> all = read_all(*log);
  EXPECT_EQ(tags(all), (std::vector<int>{1, 2, 3, 4, 0}));
  EXPECT_EQ(all[2].topic, "/points");  // row 1 before row 3 at the same stamp
  EXPECT_TRUE(all[4].data.empty());
  EXPECT_EQ(tags(read_all(*log, {"/points"})), (std::vector<int>{2, 3}));
  EXPECT_TRUE(read_all(*log, {"/idle", "/unknown"}).empty());
}

TEST(Rosbag2Sqlite, SplitBagFolderReadsItsFilesInOrder) {
  TempDir dir;
  fs::create_directories(dir / "bag");
  make_db(dir / "bag" / "bag_0.db3", 1'000'000'000'000'000'000);
  make_db(dir / "bag" / "bag_1.db3", 1'000'000'010'000'000'000);
  write_text(dir / "bag" / "metadata.yaml",
             "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
             "  relative_file_paths:\n    - bag_0.db3\n    - bag_1.db3\n  compression_format: \"\"\n"
             "  compression_mode: \"\"\n");
  const auto log = open_message_log(dir / "bag");
  EXPECT_EQ(log->format(), "rosbag2 sqlite3");
  EXPECT_EQ(log->path(), dir / "bag");
  ASSERT_EQ(log->topics().size(), 3u);
  EXPECT_EQ(topic(*log, "/odom").count, 6u);
  EXPECT_DOUBLE_EQ(topic(*log, "/odom").first_stamp, 1e9 + 100e-6);
  EXPECT_DOUBLE_EQ(topic(*log, "/odom").last_stamp, 1e9 + 10 + 400e-6);
  const std::vector<Read> all = read_all(*log, {"/odom"});
  ASSERT_EQ(all.size(), 6u);
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LT(all[i - 1].stamp, all[i].stamp) << i;
  for (const Read& r : all) EXPECT_EQ(r.topic, "/odom");
  log->read({}, [&](const Message& m) {  // the topics handed out are the merged ones
    EXPECT_GE(m.topic, log->topics().data());
    EXPECT_LT(m.topic, log->topics().data() + log->topics().size());
  });
}

TEST(Rosbag2Sqlite, PerMessageZstdCompression) {
  TempDir dir;
  fs::create_directories(dir / "bag");
  const std::vector<std::uint8_t> raw = bytes(7, 5000);
  std::vector<std::uint8_t> packed(ZSTD_compressBound(raw.size()));
  packed.resize(ZSTD_compress(packed.data(), packed.size(), raw.data(), raw.size(), 1));
  {
    Db db(dir / "bag" / "bag_0.db3");
    db.topic(1, "/odom", "nav_msgs/msg/Odometry");
    db.message(1, 1, 5, packed);
  }
  write_text(
      dir / "bag" / "metadata.yaml",
      "rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [bag_0.db3]\n"
      "  compression_format: zstd\n  compression_mode: MESSAGE\n");
  const std::vector<Read> all = read_all(*open_message_log(dir / "bag"));
  ASSERT_EQ(all.size(), 1u);
  EXPECT_EQ(all[0].data, raw);
}

TEST(Rosbag2Sqlite, McapStorageFolder) {
  TempDir dir;
  fs::create_directories(dir / "bag");
  {
    const auto writer = create_mcap(dir / "bag" / "bag_0.mcap");
    const std::size_t id = writer->add_topic({"/odom", "nav_msgs/Odometry"});
    writer->write(id, 10.0, bytes(1));
    writer->write(id, 11.0, bytes(2));
    writer->close();
  }
  write_text(dir / "bag" / "metadata.yaml",
             "rosbag2_bagfile_information:\n  version: 8\n  storage_identifier: mcap\n"
             "  relative_file_paths:\n    - bag_0.mcap\n");
  const auto log = open_message_log(dir / "bag");
  EXPECT_EQ(log->format(), "MCAP");
  EXPECT_EQ(tags(read_all(*log)), (std::vector<int>{1, 2}));
  EXPECT_EQ(topic(*log, "/odom").count, 2u);
}

// ---------------------------------------------------------------------------------------------------------
// Bad input.

std::string open_and_read(const fs::path& path) {
  try {
    read_all(*open_message_log(path));
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(Rosbag2BadInput, FoldersAndMetadata) {
  TempDir dir;
  fs::create_directories(dir / "empty");
  EXPECT_NE(open_and_read(dir / "empty").find("metadata.yaml"), std::string::npos);
  fs::create_directories(dir / "bag");
  make_db(dir / "bag" / "bag_0.db3");
  const auto with = [&](const std::string& yaml) {
    write_text(dir / "bag" / "metadata.yaml", yaml);
    return open_and_read(dir / "bag");
  };
  EXPECT_NE(
      with("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [gone.db3]\n")
          .find("gone.db3"),
      std::string::npos);
  EXPECT_NE(with("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n").find("relative_file_paths"),
            std::string::npos);
  EXPECT_NE(with("rosbag2_bagfile_information: [unclosed\n").find("metadata.yaml"), std::string::npos);
  EXPECT_NE(with("something_else: 1\n").find("rosbag2_bagfile_information"), std::string::npos);
  EXPECT_NE(
      with("rosbag2_bagfile_information:\n  storage_identifier: zip\n  relative_file_paths: [bag_0.db3]\n")
          .find("zip"),
      std::string::npos);
  EXPECT_NE(
      with("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: [bag_0.db3]\n"
           "  compression_format: zstd\n  compression_mode: FILE\n")
          .find("decompress"),
      std::string::npos);
  EXPECT_EQ(with("rosbag2_bagfile_information:\n  storage_identifier: sqlite3\n  relative_file_paths: "
                 "[bag_0.db3]\n"),
            "");
}

TEST(Rosbag2BadInput, NotARosbag2Database) {
  TempDir dir;
  write_text(dir / "text.db3", "just some text, long enough to have sixteen bytes\n");
  EXPECT_NE(open_and_read(dir / "text.db3").find("text.db3"), std::string::npos);
  EXPECT_THROW(open_rosbag2_sqlite(dir / "text.db3"), InputError);
  write_text(dir / "empty.db3", "");
  EXPECT_NE(open_and_read(dir / "empty.db3").find("empty"), std::string::npos);
  {
    sqlite3* db = nullptr;
    sqlite3_open((dir / "other.db3").c_str(), &db);
    sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  EXPECT_NE(open_and_read(dir / "other.db3").find("not a rosbag2 database"), std::string::npos);
  make_db(dir / "bag.db3");
  fs::copy_file(dir / "bag.db3", dir / "bag.mcap");
  EXPECT_NE(open_and_read(dir / "bag.mcap").find("sqlite3 database"), std::string::npos);
}

TEST(Rosbag2BadInput, TruncatedAndCorruptDatabases) {
  const fs::path real = kRosbag2 / "nebula_vlp16" / "1673400471837873222_0.db3";
  SKIP_WITHOUT(real);
  TempDir dir;
  std::ifstream in(real, std::ios::binary);
  const std::vector<char> bytes{std::istreambuf_iterator<char>(in), {}};
  const auto write = [&](const std::vector<char>& b) {
    std::ofstream(dir / "x.db3", std::ios::binary | std::ios::trunc)
        .write(b.data(), static_cast<std::streamsize>(b.size()));
  };
  for (const std::size_t cut :
       {std::size_t{20}, std::size_t{100}, std::size_t{4096}, bytes.size() / 2, bytes.size() - 4096}) {
    write(std::vector<char>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)));
    EXPECT_NE(open_and_read(dir / "x.db3"), "") << "cut at " << cut;
  }
  std::mt19937 rng(3);
  for (int trial = 0; trial < 40; ++trial) {  // any outcome but a crash
    std::vector<char> b = bytes;
    for (int k = 0; k < 8; ++k) b[rng() % 8192] = static_cast<char>(rng());
    write(b);
    open_and_read(dir / "x.db3");
  }
}

}  // namespace
}  // namespace perennial::sensor::recording
