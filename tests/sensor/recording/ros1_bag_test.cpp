#include "perennial/sensor/recording/ros1_bag.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"
#include "recording_test_dir.hpp"

namespace perennial::sensor::recording {
namespace {

namespace fs = std::filesystem;

using perennial::sensor::recording::testing::TempDir;

const fs::path kRealBag = fs::path(PERENNIAL_SHARED_DATA_DIR) / "rosbag" / "robot_localization_test1.bag";

#define SKIP_WITHOUT_REAL_BAG() \
  if (!fs::exists(kRealBag)) GTEST_SKIP() << kRealBag.string() << " is absent (shared data not installed)"

struct ReadMessage {
  std::string topic;
  double stamp = 0.0;
  std::vector<std::uint8_t> data;
};

std::vector<ReadMessage> read_all(const MessageLog& log, const std::vector<std::string>& topics = {}) {
  std::vector<ReadMessage> out;
  log.read(topics, [&](const Message& m) {
    out.push_back({m.topic->name, m.stamp, {m.data.begin(), m.data.end()}});
  });
  return out;
}

void write_file(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

std::string read_file(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Opens and reads everything: bad input must show up as an InputError at one of the two steps.
void open_and_read(const fs::path& bag) {
  const auto log = open_ros1_bag(bag);
  log->read({}, [](const Message&) {});
}

TEST(Ros1BagReader, ListsTheTopicsOfARealBag) {
  SKIP_WITHOUT_REAL_BAG();
  const auto log = open_ros1_bag(kRealBag);
  EXPECT_EQ(log->format(), "ROS 1 bag");
  EXPECT_EQ(log->path(), kRealBag);
  const auto& topics = log->topics();
  ASSERT_EQ(topics.size(), 3u);
  const std::array<std::array<std::string, 2>, 3> expected{
      {{"/fix", "sensor_msgs/NavSatFix"},
       {"/husky_velocity_controller/odom", "nav_msgs/Odometry"},
       {"/imu/data", "sensor_msgs/Imu"}}};
  const std::array<std::size_t, 3> counts{989, 3952, 11865};
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(topics[i].name, expected[i][0]);
    EXPECT_EQ(topics[i].type, expected[i][1]);
    EXPECT_EQ(topics[i].serialization, Serialization::kRos1);
    EXPECT_EQ(topics[i].count, counts[i]);
    EXPECT_GT(topics[i].first_stamp, 1e9);  // a UNIX time
    EXPECT_LT(topics[i].first_stamp, topics[i].last_stamp);
  }
}

TEST(Ros1BagReader, ReadsARealBagInTimeOrder) {
  SKIP_WITHOUT_REAL_BAG();
  const auto log = open_ros1_bag(kRealBag);
  std::map<std::string, std::size_t> counts;
  std::map<std::string, std::array<double, 2>> span;  // first, last stamp seen
  double previous = 0.0;
  std::size_t total = 0;
  bool fix_checked = false;
  log->read({}, [&](const Message& m) {
    ASSERT_NE(m.topic, nullptr);
    EXPECT_GE(m.stamp, previous);
    previous = m.stamp;
    if (counts[m.topic->name]++ == 0) span[m.topic->name][0] = m.stamp;
    span[m.topic->name][1] = m.stamp;
    ++total;
    if (m.topic->name == "/fix" && !fix_checked) {
      // Raw ROS 1 bytes: Header (seq, stamp, frame_id), status (int8, uint16), 3 + 9 float64, uint8.
      ASSERT_GE(m.data.size(), 16u);
      const std::uint32_t frame_id_size =
          m.data[12] | (m.data[13] << 8) | (m.data[14] << 16) | (m.data[15] << 24);
      EXPECT_EQ(m.data.size(), 16u + frame_id_size + 3u + 96u + 1u);
      fix_checked = true;
    }
  });
  EXPECT_TRUE(fix_checked);
  EXPECT_EQ(total, 989u + 3952u + 11865u);
  for (const TopicInfo& topic : log->topics()) {
    EXPECT_EQ(counts[topic.name], topic.count) << topic.name;
    EXPECT_DOUBLE_EQ(span[topic.name][0], topic.first_stamp) << topic.name;
    EXPECT_DOUBLE_EQ(span[topic.name][1], topic.last_stamp) << topic.name;
  }
}

TEST(Ros1BagReader, ReadsASubsetOfTopics) {
  SKIP_WITHOUT_REAL_BAG();
  const auto log = open_ros1_bag(kRealBag);
  const auto messages = read_all(*log, {"/fix", "/imu/data"});
  std::map<std::string, std::size_t> counts;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    ++counts[messages[i].topic];
    if (i > 0) {
      EXPECT_GE(messages[i].stamp, messages[i - 1].stamp);
    }
  }
  EXPECT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts["/fix"], 989u);
  EXPECT_EQ(counts["/imu/data"], 11865u);
  EXPECT_EQ(read_all(*log, {"/husky_velocity_controller/odom"}).size(), 3952u);
  EXPECT_TRUE(read_all(*log, {"/not_in_the_bag"}).empty());
}

TEST(Ros1BagReader, LetsCallbackExceptionsThrough) {
  SKIP_WITHOUT_REAL_BAG();
  const auto log = open_ros1_bag(kRealBag);
  EXPECT_THROW(log->read({}, [](const Message&) { throw std::logic_error("stop"); }), std::logic_error);
}

// Messages of arbitrary bytes on two topics, interleaved in time; big enough for several chunks.
struct Written {
  std::size_t topic;  // 0 imu, 1 odom
  double stamp;
  std::vector<std::uint8_t> data;
};
std::vector<Written> make_messages(std::size_t count) {
  std::mt19937 random(42);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<std::size_t> size(200, 1000);
  std::vector<Written> messages;
  for (std::size_t i = 0; i < count; ++i) {
    Written m{i % 4 == 3 ? 1u : 0u, 1700000000.0 + 0.005 * static_cast<double>(i), {}};
    m.data.resize(size(random));
    for (auto& b : m.data) b = static_cast<std::uint8_t>(byte(random));
    messages.push_back(std::move(m));
  }
  return messages;
}

TEST(Ros1BagWriter, RoundTripsThroughLibrosbag) {
  const TempDir dir;
  const fs::path bag = dir / "round_trip.bag";
  const auto messages = make_messages(3000);
  {
    const auto writer = create_ros1_bag(bag);
    EXPECT_EQ(writer->serialization(), Serialization::kRos1);
    const std::array<std::size_t, 2> ids{writer->add_topic({"/imu/data", "sensor_msgs/Imu"}),
                                         writer->add_topic({"/odom", "nav_msgs/msg/Odometry"})};
    writer->add_topic({"/unused", "sensor_msgs/Imu"});
    for (const Written& m : messages) writer->write(ids[m.topic], m.stamp, m.data);
    EXPECT_FALSE(fs::exists(bag));  // only bag.tmp until close()
    EXPECT_TRUE(fs::exists(bag.string() + ".tmp"));
    writer->close();
  }
  EXPECT_FALSE(fs::exists(bag.string() + ".tmp"));
  EXPECT_GT(fs::file_size(bag), 2u * 768u * 1024u);  // at least three chunks

  const auto log = open_ros1_bag(bag);
  const auto& topics = log->topics();
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[0].name, "/imu/data");
  EXPECT_EQ(topics[0].type, "sensor_msgs/Imu");
  EXPECT_EQ(topics[0].count, 2250u);
  EXPECT_NEAR(topics[0].first_stamp, messages[0].stamp, 1e-6);
  EXPECT_NEAR(topics[0].last_stamp, messages[2998].stamp, 1e-6);
  EXPECT_EQ(topics[1].name, "/odom");
  EXPECT_EQ(topics[1].type, "nav_msgs/Odometry");  // written in the ROS 1 spelling
  EXPECT_EQ(topics[1].count, 750u);
  EXPECT_NEAR(topics[1].first_stamp, messages[3].stamp, 1e-6);
  EXPECT_NEAR(topics[1].last_stamp, messages[2999].stamp, 1e-6);
  EXPECT_EQ(topics[2].name, "/unused");
  EXPECT_EQ(topics[2].count, 0u);

  const auto read = read_all(*log);
  ASSERT_EQ(read.size(), messages.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    ASSERT_EQ(read[i].topic, messages[i].topic == 0 ? "/imu/data" : "/odom") << i;
    ASSERT_NEAR(read[i].stamp, messages[i].stamp, 1e-6) << i;
    ASSERT_EQ(read[i].data, messages[i].data) << i;
  }

  const auto connections = ros1_bag_connections(bag);
  ASSERT_EQ(connections.size(), 3u);
  for (const auto& [topic, type, md5] : connections) {
    const MessageSchema* schema = find_message_schema(type);
    ASSERT_NE(schema, nullptr) << topic << " " << type;
    EXPECT_EQ(md5, schema->md5) << topic;
  }
}

TEST(Ros1BagWriter, KeepsNanoseconds) {
  const TempDir dir;
  const fs::path bag = dir / "times.bag";
  const std::vector<std::uint8_t> data{1, 2, 3};
  {
    const auto writer = create_ros1_bag(bag);
    const auto id = writer->add_topic({"/imu", "sensor_msgs/Imu"});
    writer->write(id, 1e-9, data);  // the earliest time rosbag reads
    writer->write(id, 12.000000001, data);
    writer->write(id, 4294967295.5, data);
  }  // closed by the destructor
  const auto read = read_all(*open_ros1_bag(bag));
  ASSERT_EQ(read.size(), 3u);
  EXPECT_EQ(read[0].stamp, 1e-9);
  EXPECT_DOUBLE_EQ(read[1].stamp, 12.000000001);
  EXPECT_DOUBLE_EQ(read[2].stamp, 4294967295.5);
}

TEST(Ros1BagWriter, WritesAnEmptyBag) {
  const TempDir dir;
  const fs::path bag = dir / "empty.bag";
  create_ros1_bag(bag)->close();
  const auto log = open_ros1_bag(bag);
  EXPECT_TRUE(log->topics().empty());
  EXPECT_TRUE(read_all(*log).empty());
}

TEST(Ros1BagWriter, RejectsUnknownTypesAndBadCalls) {
  const TempDir dir;
  const fs::path bag = dir / "bad_calls.bag";
  const auto writer = create_ros1_bag(bag);
  EXPECT_THROW(writer->add_topic({"/x", "std_msgs/NotAType"}), OptionsError);
  const auto id = writer->add_topic({"/imu", "sensor_msgs/Imu"});
  EXPECT_THROW(writer->add_topic({"/imu", "sensor_msgs/Imu"}), OptionsError);
  const std::vector<std::uint8_t> data{1};
  EXPECT_THROW(writer->write(id + 5, 1.0, data), OptionsError);
  EXPECT_THROW(writer->write(id, -1.0, data), InputError);
  EXPECT_THROW(writer->write(id, 0.0, data), InputError);  // rosbag would skip it
  EXPECT_THROW(writer->write(id, std::numeric_limits<double>::quiet_NaN(), data), InputError);
  EXPECT_THROW(writer->write(id, 4294967296.0, data), InputError);
  writer->write(id, 1.0, data);  // the writer still works
  writer->close();
  EXPECT_EQ(read_all(*open_ros1_bag(bag)).size(), 1u);
  EXPECT_THROW(writer->write(id, 2.0, data), OptionsError);
}

TEST(Ros1BagWriter, LeavesNoBagWhenAnExceptionInterruptsIt) {
  const TempDir dir;
  const fs::path bag = dir / "interrupted.bag";
  try {
    const auto writer = create_ros1_bag(bag);
    writer->write(writer->add_topic({"/imu", "sensor_msgs/Imu"}), 1.0, std::vector<std::uint8_t>{1, 2});
    throw std::runtime_error("simulation failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_FALSE(fs::exists(bag));
  EXPECT_FALSE(fs::exists(bag.string() + ".tmp"));
}

TEST(Ros1BagWriter, CannotCreateInAMissingFolder) {
  const TempDir dir;
  const fs::path bag = dir / "no_such_folder" / "x.bag";
  try {
    create_ros1_bag(bag);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bag.string()), std::string::npos) << e.what();
  }
}

TEST(Ros1BagReader, RejectsFilesThatAreNotBags) {
  const TempDir dir;
  const auto expect_error = [](const fs::path& file, const std::string& part) {
    try {
      open_and_read(file);
      ADD_FAILURE() << file << ": no InputError";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file.string()), std::string::npos) << message;
      EXPECT_NE(message.find(part), std::string::npos) << message;
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    }
  };
  expect_error(dir / "missing.bag", "cannot open");
  write_file(dir / "zeros.bag", std::string(8192, '\0'));
  expect_error(dir / "zeros.bag", "not a ROS 1 bag (no '#ROSBAG V2.0' magic; it starts with bytes 00 00");
  write_file(dir / "empty.bag", "");
  expect_error(dir / "empty.bag", "the file is empty");
  write_file(dir / "text.bag", "SQLite format 3");
  expect_error(dir / "text.bag", "it starts with \"SQLite format 3\"");
  write_file(dir / "magic_only.bag", "#ROSBAG V2.0\n");
  expect_error(dir / "magic_only.bag", "truncated ROS 1 bag");
  expect_error(dir / "", "a folder");
}

TEST(Ros1BagReader, RejectsTruncatedAndDamagedBags) {
  const TempDir dir;
  const fs::path bag = dir / "whole.bag";
  {
    const auto writer = create_ros1_bag(bag);
    const std::array<std::size_t, 2> ids{writer->add_topic({"/imu", "sensor_msgs/Imu"}),
                                         writer->add_topic({"/odom", "nav_msgs/Odometry"})};
    for (const Written& m : make_messages(2000)) writer->write(ids[m.topic], m.stamp, m.data);
  }
  const std::string whole = read_file(bag);
  ASSERT_GT(whole.size(), 1'000'000u);
  // Cut inside the bag header, a chunk header, a chunk, the index section and the last record.
  for (const std::size_t size : {std::size_t{20}, std::size_t{4200}, std::size_t{300'000}, whole.size() / 2,
                                 whole.size() - 200, whole.size() - 3}) {
    const fs::path cut = dir / ("cut_" + std::to_string(size) + ".bag");
    write_file(cut, whole.substr(0, size));
    try {
      open_and_read(cut);
      ADD_FAILURE() << "cut at " << size << ": no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(cut.string() + ": truncated ROS 1 bag"), std::string::npos)
          << e.what();
    }
  }
  // A bag whose recording was interrupted: index_pos is 0.
  std::string unindexed = whole;
  const auto index_pos = unindexed.find("index_pos=");
  ASSERT_NE(index_pos, std::string::npos);
  unindexed.replace(index_pos + 10, 8, std::string(8, '\0'));
  write_file(dir / "unindexed.bag", unindexed);
  try {
    open_and_read(dir / "unindexed.bag");
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no index"), std::string::npos) << e.what();
  }
  // Garbage in the middle of the first chunk: record lengths become nonsense.
  std::string damaged = whole;
  for (std::size_t i = 4200; i < 300'000; ++i) damaged[i] = static_cast<char>(0xFF);
  write_file(dir / "damaged.bag", damaged);
  EXPECT_THROW(open_and_read(dir / "damaged.bag"), InputError);
}

// Found by fuzzing (fuzz_ros1_bag): librosbag's header parser (ros::Header::parse) trusts field lengths, and
// a bag header field claiming more bytes than the header holds read ~1 MB past a heap buffer (ASan). The
// bag is now walked before librosbag sees it: bad lengths and offsets are InputErrors naming the record.
TEST(Ros1BagReader, RejectsHeaderFieldsAndOffsetsPointingOutside) {
  const TempDir dir;
  const auto expect_damaged = [&](const std::string& name, const std::string& bytes,
                                  const std::string& part) {
    write_file(dir / name, bytes);
    try {
      open_and_read(dir / name);
      ADD_FAILURE() << name << ": no InputError";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find((dir / name).string() + ": damaged ROS 1 bag"), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  const auto u32 = [](std::uint32_t v) {
    return std::string{static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                       static_cast<char>(v >> 24)};
  };
  // The reduced fuzzer input: the bag header's third field says 0x000f0000 bytes in a 69-byte header.
  const std::string field1 = "chunk_count=" + u32(0), field2 = "op=\x03";
  const std::string header = u32(static_cast<std::uint32_t>(field1.size())) + field1 +
                             u32(static_cast<std::uint32_t>(field2.size())) + field2 + u32(0x000f0000) +
                             "index";
  expect_damaged("field.bag",
                 "#ROSBAG V2.0\n" + u32(static_cast<std::uint32_t>(header.size())) + header + u32(0),
                 "record at offset 13 has a header field of 983040 bytes in the 5 bytes left");
  // A bag whose index_pos, chunk_pos or index entries point between records.
  const fs::path bag = dir / "whole.bag";
  {
    const auto writer = create_ros1_bag(bag);
    const std::size_t id = writer->add_topic({"/imu", "sensor_msgs/Imu"});
    for (const Written& m : make_messages(50)) writer->write(id, m.stamp, m.data);
  }
  const std::string whole = read_file(bag);
  ASSERT_NO_THROW(open_and_read(bag));
  const auto replaced = [&](const std::string& key, const std::string& value) {
    std::string b = whole;
    const auto at = b.find(key);
    EXPECT_NE(at, std::string::npos) << key;
    b.replace(at + key.size(), value.size(), value);
    return b;
  };
  expect_damaged("index_pos.bag", replaced("index_pos=", u32(14) + u32(0)), "index_pos 14 is not the offset");
  expect_damaged("chunk_pos.bag", replaced("chunk_pos=", u32(15) + u32(0)),
                 "chunk_pos 15 that is not a chunk");
}

TEST(Ros1BagReader, RejectsATruncatedRealBag) {
  SKIP_WITHOUT_REAL_BAG();
  const TempDir dir;
  const std::string whole = read_file(kRealBag);
  for (const std::size_t size : {whole.size() / 3, whole.size() - 100}) {
    const fs::path cut = dir / ("cut_" + std::to_string(size) + ".bag");
    write_file(cut, whole.substr(0, size));
    EXPECT_THROW(open_and_read(cut), InputError) << "cut at " << size;
  }
}

}  // namespace
}  // namespace perennial::sensor::recording
