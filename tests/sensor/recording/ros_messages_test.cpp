// The ROS message codecs (ros_messages.hpp) and definitions (message_schemas.hpp): MD5 sums recomputed from
// the definitions and compared with a real bag's, round trips, hand-laid-out bytes, every truncation, and
// the VelodyneScan messages of a real rosbag2 recording re-encoded byte for byte.
#include "perennial/sensor/recording/ros_messages.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"

namespace perennial::sensor::recording {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---- MD5 (RFC 1321), only to recompute the ROS 1 sums ----

std::string md5_hex(std::string_view text) {
  static constexpr std::array<std::uint32_t, 16> kShift = {7, 12, 17, 22, 5, 9,  14, 20,
                                                           4, 11, 16, 23, 6, 10, 15, 21};
  std::array<std::uint32_t, 64> k{};
  for (std::size_t i = 0; i < 64; ++i) {
    k[i] =
        static_cast<std::uint32_t>(std::floor(std::abs(std::sin(static_cast<double>(i + 1))) * 4294967296.0));
  }
  Bytes msg(text.begin(), text.end());
  const std::uint64_t bits = 8 * static_cast<std::uint64_t>(msg.size());
  msg.push_back(0x80);
  while (msg.size() % 64 != 56) msg.push_back(0);
  for (int i = 0; i < 8; ++i) msg.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
  std::array<std::uint32_t, 4> h = {0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476};
  for (std::size_t chunk = 0; chunk < msg.size(); chunk += 64) {
    std::array<std::uint32_t, 16> m{};
    for (std::size_t i = 0; i < 64; ++i)
      m[i / 4] |= static_cast<std::uint32_t>(msg[chunk + i]) << (8 * (i % 4));
    std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3];
    for (std::size_t i = 0; i < 64; ++i) {
      std::uint32_t f = 0;
      std::size_t g = 0;
      if (i < 16) {
        f = (b & c) | (~b & d);
        g = i;
      } else if (i < 32) {
        f = (d & b) | (~d & c);
        g = (5 * i + 1) % 16;
      } else if (i < 48) {
        f = b ^ c ^ d;
        g = (3 * i + 5) % 16;
      } else {
        f = c ^ (b | ~d);
        g = (7 * i) % 16;
      }
      f += a + k[i] + m[g];
      a = d;
      d = c;
      c = b;
      b += std::rotl(f, static_cast<int>(kShift[(i / 16) * 4 + i % 4]));
    }
    h[0] += a;
    h[1] += b;
    h[2] += c;
    h[3] += d;
  }
  std::string hex;
  for (const std::uint32_t w : h) {
    for (int i = 0; i < 4; ++i) {
      constexpr std::string_view kDigits = "0123456789abcdef";
      const auto byte = (w >> (8 * i)) & 0xff;
      hex += kDigits[byte >> 4];
      hex += kDigits[byte & 0xf];
    }
  }
  return hex;
}

TEST(Md5, KnownVectors) {
  EXPECT_EQ(md5_hex(""), "d41d8cd98f00b204e9800998ecf8427e");
  EXPECT_EQ(md5_hex("abc"), "900150983cd24fb0d6963f7d28e17f72");
  EXPECT_EQ(md5_hex(std::string(1000, 'a')), "cabe45dcc9ae5b66ba86600cca6b8ba8");
}

// ---- a small .msg reader: the full definition's sections, their fields and constants ----

struct MsgLine {
  std::string type, name, value;  // value: constants only
  bool constant = false;
};
using Sections = std::map<std::string, std::vector<MsgLine>>;

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  return std::string(s.substr(b, s.find_last_not_of(" \t\r") - b + 1));
}

std::vector<MsgLine> parse_msg(std::string_view text) {
  std::vector<MsgLine> out;
  std::istringstream in{std::string(text)};
  for (std::string raw; std::getline(in, raw);) {
    std::string line = trim(raw);
    if (line.rfind("string ", 0) != 0 || line.find('=') == std::string::npos)
      line = trim(line.substr(0, line.find('#')));
    if (line.empty()) continue;
    MsgLine l;
    const auto space = line.find_first_of(" \t");
    l.type = line.substr(0, space);
    const std::string rest = trim(line.substr(space));
    if (const auto eq = rest.find('='); eq != std::string::npos) {
      l.constant = true;
      l.name = trim(rest.substr(0, eq));
      l.value = trim(rest.substr(eq + 1));
    } else {
      l.name = trim(rest.substr(0, rest.find_first_of(" \t")));  // a ROS 2 default value may follow
    }
    out.push_back(l);
  }
  return out;
}

const std::string kSeparator = "\n" + std::string(80, '=') + "\nMSG: ";

/// Sections by type name, the root under `root`; fails the test on a type given twice.
Sections split_definition(const std::string& root, std::string_view definition) {
  Sections out;
  std::size_t pos = definition.find(kSeparator);
  out[root] = parse_msg(definition.substr(0, pos));
  while (pos != std::string_view::npos) {
    const std::size_t name_begin = pos + kSeparator.size();
    const std::size_t name_end = definition.find('\n', name_begin);
    const std::string name(definition.substr(name_begin, name_end - name_begin));
    pos = definition.find(kSeparator, name_end);
    EXPECT_FALSE(out.contains(name)) << name << " twice in the definition of " << root;
    out[name] =
        parse_msg(definition.substr(name_end + 1, pos == std::string_view::npos ? pos : pos - name_end - 1));
  }
  return out;
}

std::string base_type(const std::string& type) { return type.substr(0, type.find('[')); }

bool is_builtin(const std::string& base) {
  static const std::set<std::string> kBuiltins = {
      "bool",  "byte",   "char",    "int8",    "uint8",  "int16",   "uint16", "int32",   "uint32",
      "int64", "uint64", "float32", "float64", "string", "wstring", "time",   "duration"};
  return kBuiltins.contains(base);
}

/// A field type's full name as ROS 1 resolves it: Header is std_msgs/Header, a bare name is the package's.
std::string resolve(const std::string& base, const std::string& within) {
  if (base == "Header") return "std_msgs/Header";
  if (base.find('/') != std::string::npos) return base;
  return within.substr(0, within.find('/')) + "/" + base;
}

/// genmsg's MD5 text: constants "type NAME=value", then fields "type name" with each message type replaced by
/// its own MD5, one per line, no trailing newline.
std::string ros1_md5(const Sections& sections, const std::string& type) {
  std::string constants, fields;
  for (const MsgLine& l : sections.at(type)) {
    if (l.constant) {
      constants += l.type + " " + l.name + "=" + l.value + "\n";
    } else if (is_builtin(base_type(l.type))) {
      fields += l.type + " " + l.name + "\n";
    } else {
      fields += ros1_md5(sections, resolve(base_type(l.type), type)) + " " + l.name + "\n";
    }
  }
  std::string text = constants + fields;
  if (!text.empty()) text.pop_back();
  return md5_hex(text);
}

/// The message types a definition's sections refer to (each must have its section).
std::set<std::string> referenced_types(const Sections& sections, bool ros1) {
  std::set<std::string> out;
  for (const auto& [type, lines] : sections) {
    for (const MsgLine& l : lines) {
      const std::string base = base_type(l.type);
      if (l.constant || is_builtin(base)) continue;
      if (!ros1) {
        EXPECT_NE(base.find('/'), std::string::npos) << base << " in " << type << " is not qualified";
      }
      out.insert(resolve(base, type));
    }
  }
  return out;
}

const std::vector<std::string> kAllTypes = {types::kPointCloud2, types::kVelodyneScan, types::kOdometry,
                                            types::kImu,         types::kNavSatFix,    types::kTFMessage};

TEST(MessageSchemas, FoundByEitherSpelling) {
  for (const std::string& type : kAllTypes) {
    const MessageSchema* s = find_message_schema(type);
    ASSERT_NE(s, nullptr) << type;
    EXPECT_EQ(s->type, type);
    EXPECT_EQ(ros1_type_name(s->ros2_type), type);
    EXPECT_EQ(find_message_schema(s->ros2_type), s);
    EXPECT_EQ(s->md5.size(), 32U);
  }
  EXPECT_EQ(find_message_schema("std_msgs/String"), nullptr);
  EXPECT_EQ(find_message_schema("sensor_msgs/msg/Image"), nullptr);
  EXPECT_EQ(find_message_schema(""), nullptr);
  EXPECT_EQ(ros1_type_name("sensor_msgs/msg/Imu"), "sensor_msgs/Imu");
  EXPECT_EQ(ros1_type_name("sensor_msgs/Imu"), "sensor_msgs/Imu");
  EXPECT_EQ(ros1_type_name("std_srvs/srv/Trigger"), "std_srvs/srv/Trigger");
  EXPECT_EQ(ros1_type_name("Header"), "Header");
}

TEST(MessageSchemas, Ros1Md5sAreThoseOfTheDefinitions) {
  // The sums rosbag and roscpp use for these types.
  const std::map<std::string, std::string> known = {
      {types::kOdometry, "cd5e73d190d741a2f92e81eda573aca7"},
      {types::kImu, "6a62c6daae103f4ff57a132d6f95cec2"},
      {types::kNavSatFix, "2d3a8cd499b9b4a0249fb98fd05cfa48"},
      {types::kPointCloud2, "1158d486dd51d683ce2f1be655c3c181"},
      {types::kTFMessage, "94810edda583a504dfda3829e70d7eec"},
      {types::kVelodyneScan, "50804fc9533a0e579e6322c04ae70566"}};
  for (const std::string& type : kAllTypes) {
    const MessageSchema& s = *find_message_schema(type);
    const Sections sections = split_definition(type, s.ros1_definition);
    EXPECT_EQ(ros1_md5(sections, type), s.md5) << type;
    EXPECT_EQ(s.md5, known.at(type));
    // Each dependency given once, none missing, none extra.
    std::set<std::string> deps;
    for (const auto& [name, lines] : sections) {
      if (name != type) deps.insert(name);
    }
    EXPECT_EQ(referenced_types(sections, true), deps) << type;
    EXPECT_EQ(s.ros1_definition.back(), '\n');
    EXPECT_NE(s.ros1_definition.substr(s.ros1_definition.size() - 2), "\n\n");
  }
}

std::vector<std::string> field_names(const std::vector<MsgLine>& lines) {
  std::vector<std::string> out;
  for (const MsgLine& l : lines) out.push_back((l.constant ? "const " : "") + l.name);
  return out;
}

TEST(MessageSchemas, Ros2DefinitionsHaveTheRos2FieldSets) {
  for (const std::string& type : kAllTypes) {
    const MessageSchema& s = *find_message_schema(type);
    const Sections ros2 = split_definition(type, s.ros2_definition);
    std::set<std::string> deps;
    for (const auto& [name, lines] : ros2) {
      if (name != type) deps.insert(name);
      EXPECT_EQ(name.find("/msg/"), std::string::npos) << name;  // "MSG: pkg/Type", as rosbag2 writes it
    }
    EXPECT_EQ(referenced_types(ros2, false), deps) << type;
    ASSERT_TRUE(ros2.contains("std_msgs/Header")) << type;
    const std::vector<MsgLine>& header = ros2.at("std_msgs/Header");
    ASSERT_EQ(header.size(), 2U);
    EXPECT_EQ(header[0].type + " " + header[0].name, "builtin_interfaces/Time stamp");
    EXPECT_EQ(header[1].type + " " + header[1].name, "string frame_id");
    const std::vector<MsgLine>& time = ros2.at("builtin_interfaces/Time");
    ASSERT_EQ(time.size(), 2U);
    EXPECT_EQ(time[0].type + " " + time[0].name, "int32 sec");
    EXPECT_EQ(time[1].type + " " + time[1].name, "uint32 nanosec");
    // Otherwise the same names (fields and constants) as in ROS 1.
    const Sections ros1 = split_definition(type, s.ros1_definition);
    for (const auto& [name, lines] : ros1) {
      if (name == "std_msgs/Header") continue;
      ASSERT_TRUE(ros2.contains(name)) << name << " in " << type;
      EXPECT_EQ(field_names(lines), field_names(ros2.at(name))) << name;
    }
  }
  const Sections scan =
      split_definition(types::kVelodyneScan, find_message_schema(types::kVelodyneScan)->ros2_definition);
  const std::vector<MsgLine>& packet = scan.at("velodyne_msgs/VelodynePacket");
  ASSERT_EQ(packet.size(), 2U);
  EXPECT_EQ(packet[0].type + " " + packet[0].name, "builtin_interfaces/Time stamp");
  EXPECT_EQ(packet[1].type + " " + packet[1].name, "uint8[1206] data");
}

// ---- the connection records of a real ROS 1 bag (format 2.0: records of header fields + data) ----

std::map<std::string, std::string> header_fields(std::string_view bytes) {
  std::map<std::string, std::string> out;
  std::size_t pos = 0;
  while (pos + 4 <= bytes.size()) {
    std::uint32_t len = 0;
    for (int i = 0; i < 4; ++i)
      len |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(bytes[pos + i])) << (8 * i);
    pos += 4;
    if (len > bytes.size() - pos) break;
    const std::string_view field = bytes.substr(pos, len);
    pos += len;
    if (const auto eq = field.find('='); eq != std::string_view::npos)
      out[std::string(field.substr(0, eq))] = field.substr(eq + 1);
  }
  return out;
}

/// type -> connection fields (type, md5sum, message_definition) of the bag's top-level connection records.
std::map<std::string, std::map<std::string, std::string>> bag_connections(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bag((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::map<std::string, std::map<std::string, std::string>> out;
  const std::string_view all(bag);
  std::size_t pos = std::string_view("#ROSBAG V2.0\n").size();
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<std::uint32_t>(static_cast<std::uint8_t>(all[at + i])) << (8 * i);
    return v;
  };
  while (pos + 4 <= all.size()) {
    const std::uint32_t header_len = u32(pos);
    if (header_len > all.size() - pos - 4) break;
    const auto header = header_fields(all.substr(pos + 4, header_len));
    pos += 4 + header_len;
    if (pos + 4 > all.size()) break;
    const std::uint32_t data_len = u32(pos);
    if (data_len > all.size() - pos - 4) break;
    if (header.contains("op") && header.at("op") == "\x07") {
      auto conn = header_fields(all.substr(pos + 4, data_len));
      out[conn["type"]] = conn;
    }
    pos += 4 + data_len;
  }
  return out;
}

const std::filesystem::path kSharedData(PERENNIAL_SHARED_DATA_DIR);

TEST(MessageSchemas, Ros1DefinitionsAgreeWithARealBag) {
  const auto path = kSharedData / "rosbag" / "robot_localization_test1.bag";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const auto connections = bag_connections(path);
  int checked = 0;
  for (const std::string type : {types::kOdometry, types::kImu, types::kNavSatFix}) {
    ASSERT_TRUE(connections.contains(type)) << type;
    const auto& conn = connections.at(type);
    const MessageSchema& s = *find_message_schema(type);
    EXPECT_EQ(conn.at("md5sum"), s.md5);
    const Sections theirs = split_definition(type, conn.at("message_definition"));
    EXPECT_EQ(ros1_md5(theirs, type), s.md5);
    // Section by section the same fields and constants (the texts differ in trailing blanks only).
    const Sections ours = split_definition(type, s.ros1_definition);
    ASSERT_EQ(theirs.size(), ours.size()) << type;
    for (const auto& [name, lines] : theirs) {
      ASSERT_TRUE(ours.contains(name)) << name;
      std::vector<std::string> a, b;
      for (const MsgLine& l : lines) a.push_back(l.type + " " + l.name + "=" + l.value);
      for (const MsgLine& l : ours.at(name)) b.push_back(l.type + " " + l.name + "=" + l.value);
      EXPECT_EQ(a, b) << name;
    }
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

// ---- messages: samples, comparisons ----

Header sample_header(std::uint32_t seq, const std::string& frame) {
  return {seq, {1673400471, 837873222}, frame};
}

PointCloud2 sample_cloud() {
  PointCloud2 m;
  m.header = sample_header(11, "velodyne");
  m.height = 1;
  m.width = 3;
  m.fields = {{"x", 0, PointField::kFloat32, 1},
              {"y", 4, PointField::kFloat32, 1},
              {"intensity", 8, PointField::kUint8, 1}};
  m.is_bigendian = false;
  m.point_step = 9;
  m.row_step = 27;
  for (int i = 0; i < 27; ++i) m.data.push_back(static_cast<std::uint8_t>(i * 7 + 1));
  m.is_dense = true;
  return m;
}

VelodyneScan sample_scan(std::size_t packets) {
  VelodyneScan m;
  m.header = sample_header(5, "velodyne");
  for (std::size_t p = 0; p < packets; ++p) {
    VelodynePacket packet;
    packet.stamp = {1673400471, static_cast<std::uint32_t>(1000 * p + 3)};
    for (std::size_t i = 0; i < packet.data.size(); ++i)
      packet.data[i] = static_cast<std::uint8_t>(i * 13 + p);
    m.packets.push_back(packet);
  }
  return m;
}

Odometry sample_odometry() {
  Odometry m;
  m.header = sample_header(3, "odom");
  m.child_frame_id = "base_link";
  m.position = {1.5, -2.25, 0.125};
  m.orientation = {0.0, 0.0, std::sin(0.3), std::cos(0.3)};
  for (std::size_t i = 0; i < 36; ++i) {
    m.pose_covariance[i] = 0.01 * static_cast<double>(i);
    m.twist_covariance[i] = -0.5 * static_cast<double>(i);
  }
  m.linear = {3.0, 0.1, 0.0};
  m.angular = {0.0, 0.0, -0.2};
  return m;
}

Imu sample_imu(const std::string& frame) {
  Imu m;
  m.header = sample_header(7, frame);
  m.orientation = {0.1, 0.2, 0.3, 0.9};
  for (std::size_t i = 0; i < 9; ++i) {
    m.orientation_covariance[i] = 1.0 + static_cast<double>(i);
    m.angular_velocity_covariance[i] = 10.0 + static_cast<double>(i);
    m.linear_acceleration_covariance[i] = 20.0 + static_cast<double>(i);
  }
  m.angular_velocity = {0.01, -0.02, 0.03};
  m.linear_acceleration = {0.5, -0.25, 9.81};
  return m;
}

NavSatFix sample_fix() {
  NavSatFix m;
  m.header = sample_header(9, "gps");
  m.status = 2;
  m.service = 0x0105;
  m.latitude = 49.0069;
  m.longitude = 8.4037;
  m.altitude = 112.5;
  for (std::size_t i = 0; i < 9; ++i) m.position_covariance[i] = static_cast<double>(i) - 4.0;
  m.position_covariance_type = 2;
  return m;
}

TFMessage sample_tf() {
  TFMessage m;
  m.transforms.push_back({sample_header(1, "map"), "odom", {10.0, 20.0, 0.0}, {0.0, 0.0, 0.0, 1.0}});
  m.transforms.push_back({sample_header(2, "odom"), "base_link", {1.0, 2.0, 3.0}, {0.5, 0.5, 0.5, 0.5}});
  return m;
}

bool same(const Time& a, const Time& b) { return a.sec == b.sec && a.nsec == b.nsec; }
bool same(const Header& a, const Header& b) {
  return a.seq == b.seq && same(a.stamp, b.stamp) && a.frame_id == b.frame_id;
}
bool same(const Vector3& a, const Vector3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }
bool same(const Quaternion& a, const Quaternion& b) {
  return a.x == b.x && a.y == b.y && a.z == b.z && a.w == b.w;
}
bool same(const PointCloud2& a, const PointCloud2& b) {
  return same(a.header, b.header) && a.height == b.height && a.width == b.width &&
         std::equal(a.fields.begin(), a.fields.end(), b.fields.begin(), b.fields.end(),
                    [](const PointField& x, const PointField& y) {
                      return x.name == y.name && x.offset == y.offset && x.datatype == y.datatype &&
                             x.count == y.count;
                    }) &&
         a.is_bigendian == b.is_bigendian && a.point_step == b.point_step && a.row_step == b.row_step &&
         a.data == b.data && a.is_dense == b.is_dense;
}
bool same(const VelodyneScan& a, const VelodyneScan& b) {
  return same(a.header, b.header) &&
         std::equal(a.packets.begin(), a.packets.end(), b.packets.begin(), b.packets.end(),
                    [](const VelodynePacket& x, const VelodynePacket& y) {
                      return same(x.stamp, y.stamp) && x.data == y.data;
                    });
}
bool same(const Odometry& a, const Odometry& b) {
  return same(a.header, b.header) && a.child_frame_id == b.child_frame_id && same(a.position, b.position) &&
         same(a.orientation, b.orientation) && a.pose_covariance == b.pose_covariance &&
         same(a.linear, b.linear) && same(a.angular, b.angular) && a.twist_covariance == b.twist_covariance;
}
bool same(const Imu& a, const Imu& b) {
  return same(a.header, b.header) && same(a.orientation, b.orientation) &&
         a.orientation_covariance == b.orientation_covariance &&
         same(a.angular_velocity, b.angular_velocity) &&
         a.angular_velocity_covariance == b.angular_velocity_covariance &&
         same(a.linear_acceleration, b.linear_acceleration) &&
         a.linear_acceleration_covariance == b.linear_acceleration_covariance;
}
bool same(const NavSatFix& a, const NavSatFix& b) {
  return same(a.header, b.header) && a.status == b.status && a.service == b.service &&
         a.latitude == b.latitude && a.longitude == b.longitude && a.altitude == b.altitude &&
         a.position_covariance == b.position_covariance &&
         a.position_covariance_type == b.position_covariance_type;
}
bool same(const TFMessage& a, const TFMessage& b) {
  return std::equal(a.transforms.begin(), a.transforms.end(), b.transforms.begin(), b.transforms.end(),
                    [](const TransformStamped& x, const TransformStamped& y) {
                      return same(x.header, y.header) && x.child_frame_id == y.child_frame_id &&
                             same(x.translation, y.translation) && same(x.rotation, y.rotation);
                    });
}

// What survives a CDR round trip: everything but the ROS 1 header seq.
void drop_seq(Header& h) { h.seq = 0; }
template <class M>
M without_seq(M m) {
  if constexpr (requires { m.header; }) drop_seq(m.header);
  if constexpr (requires { m.transforms; }) {
    for (TransformStamped& t : m.transforms) drop_seq(t.header);
  }
  return m;
}

PointCloud2 decode(std::span<const std::uint8_t> d, Serialization s, const PointCloud2*) {
  return decode_point_cloud2(d, s);
}
VelodyneScan decode(std::span<const std::uint8_t> d, Serialization s, const VelodyneScan*) {
  return decode_velodyne_scan(d, s);
}
Odometry decode(std::span<const std::uint8_t> d, Serialization s, const Odometry*) {
  return decode_odometry(d, s);
}
Imu decode(std::span<const std::uint8_t> d, Serialization s, const Imu*) { return decode_imu(d, s); }
NavSatFix decode(std::span<const std::uint8_t> d, Serialization s, const NavSatFix*) {
  return decode_nav_sat_fix(d, s);
}
TFMessage decode(std::span<const std::uint8_t> d, Serialization s, const TFMessage*) {
  return decode_tf_message(d, s);
}

template <class M>
M decode_as(std::span<const std::uint8_t> d, Serialization s) {
  return decode(d, s, static_cast<const M*>(nullptr));
}

const char* name(Serialization s) { return s == Serialization::kRos1 ? "ROS 1" : "CDR"; }

// Round trip, then every prefix of the encoding: each must throw InputError naming the type, except (CDR)
// a prefix that only cuts the trailing padding, which must decode to the same message.
template <class M>
void check_codec(const M& m, const std::string& type) {
  for (const Serialization s : {Serialization::kRos1, Serialization::kCdr}) {
    SCOPED_TRACE(type + " " + name(s));
    const Bytes bytes = encode(m, s);
    const M expected = s == Serialization::kCdr ? without_seq(m) : m;
    EXPECT_TRUE(same(decode_as<M>(bytes, s), expected));
    if (s == Serialization::kCdr) {
      EXPECT_EQ(bytes.size() % 4, 0U);
    }
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      const Bytes prefix(bytes.begin(),
                         bytes.begin() + static_cast<std::ptrdiff_t>(n));  // exact size for ASan
      try {
        const M got = decode_as<M>(prefix, s);
        EXPECT_TRUE(s == Serialization::kCdr && n + 3 >= bytes.size() && same(got, expected))
            << "prefix " << n;
      } catch (const InputError& e) {
        EXPECT_EQ(std::string_view(e.what()).substr(0, type.size() + 1), type + ":") << e.what();
      }
    }
  }
}

TEST(RosMessages, RoundTripsAndTruncations) {
  check_codec(sample_cloud(), types::kPointCloud2);
  check_codec(PointCloud2{}, types::kPointCloud2);
  check_codec(sample_scan(2), types::kVelodyneScan);
  check_codec(VelodyneScan{}, types::kVelodyneScan);
  check_codec(sample_odometry(), types::kOdometry);
  check_codec(sample_imu("imu_link"), types::kImu);
  check_codec(sample_imu(""), types::kImu);
  check_codec(sample_fix(), types::kNavSatFix);
  check_codec(sample_tf(), types::kTFMessage);
  check_codec(TFMessage{}, types::kTFMessage);
}

// ---- hand-laid-out bytes ----

// Bytes laid out field by field, little- or big-endian, CDR-aligned or packed.
struct Layout {
  Bytes b;
  bool big = false;
  std::size_t origin = 0;  // CDR alignment origin (after the encapsulation header)
  bool aligned = false;
  void align(std::size_t n) {
    if (aligned) {
      while ((b.size() - origin) % n != 0) b.push_back(0);
    }
  }
  template <class T>
  void put(T v) {
    align(sizeof(T));
    std::uint64_t u = 0;
    if constexpr (sizeof(T) == 8) {
      u = std::bit_cast<std::uint64_t>(v);
    } else if constexpr (sizeof(T) == 4) {
      u = std::bit_cast<std::uint32_t>(v);
    } else if constexpr (sizeof(T) == 2) {
      u = std::bit_cast<std::uint16_t>(v);
    } else {
      u = std::bit_cast<std::uint8_t>(v);
    }
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      b.push_back(static_cast<std::uint8_t>(u >> (8 * (big ? sizeof(T) - 1 - i : i))));
    }
  }
  void raw(std::string_view s) { b.insert(b.end(), s.begin(), s.end()); }
};

TEST(RosMessages, Ros1ImuBytes) {
  const Imu m = sample_imu("imu");
  const Bytes bytes = encode(m, Serialization::kRos1);
  ASSERT_EQ(bytes.size(), 4U + 8 + 4 + 3 + 4 * 8 + 9 * 8 + 3 * 8 + 9 * 8 + 3 * 8 + 9 * 8);  // 315
  const Bytes start = {0x07, 0x00, 0x00, 0x00,                                              // seq 7
                       0x97, 0x10, 0xbe, 0x63,                                              // sec 1673400471
                       0x46, 0xee, 0xf0, 0x31,                                              // nsec 837873222
                       0x03, 0x00, 0x00, 0x00, 'i', 'm', 'u'};
  EXPECT_TRUE(std::equal(start.begin(), start.end(), bytes.begin()));
  Layout expected;
  expected.put<std::uint32_t>(7);
  expected.put<std::uint32_t>(1673400471);
  expected.put<std::uint32_t>(837873222);
  expected.put<std::uint32_t>(3);
  expected.raw("imu");
  for (const double v : {m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w}) expected.put(v);
  for (const double v : m.orientation_covariance) expected.put(v);
  for (const double v : {m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z}) expected.put(v);
  for (const double v : m.angular_velocity_covariance) expected.put(v);
  for (const double v : {m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z})
    expected.put(v);
  for (const double v : m.linear_acceleration_covariance) expected.put(v);
  EXPECT_EQ(bytes, expected.b);
  // orientation_covariance[0] = 1.0 at byte 19 + 32
  const Bytes one = {0, 0, 0, 0, 0, 0, 0xf0, 0x3f};
  EXPECT_TRUE(std::equal(one.begin(), one.end(), bytes.begin() + 51));
}

TEST(RosMessages, CdrImuBytesAreAligned) {
  const Imu m = sample_imu("base_link");
  const Bytes bytes = encode(m, Serialization::kCdr);
  // header 4 | stamp 8 | length 4 | "base_link\0" 10 | 2 padding to the 8-aligned orientation | 37 doubles
  ASSERT_EQ(bytes.size(), 4U + 8 + 4 + 10 + 2 + 37 * 8);  // 324
  const Bytes start = {0x00, 0x01, 0x00, 0x00, 0x97, 0x10, 0xbe, 0x63, 0x46, 0xee, 0xf0, 0x31, 0x0a, 0x00,
                       0x00, 0x00, 'b',  'a',  's',  'e',  '_',  'l',  'i',  'n',  'k',  0x00, 0x00, 0x00};
  EXPECT_TRUE(std::equal(start.begin(), start.end(), bytes.begin()));
  double x = 0.0;
  // orientation.x, 8-aligned counting from byte 4 (and the host is little-endian)
  std::memcpy(&x, bytes.data() + 28, sizeof x);
  EXPECT_EQ(x, 0.1);
}

// NavSatFix in CDR, laid out by hand: int8 status, 1 padding byte, uint16 service, padding to the 8-aligned
// latitude. Little- and big-endian.
Bytes cdr_fix_bytes(const NavSatFix& m, bool big) {
  Layout w;
  w.b = {0x00, static_cast<std::uint8_t>(big ? 0x00 : 0x01), 0x00, 0x00};
  w.big = big;
  w.origin = 4;
  w.aligned = true;
  w.put(static_cast<std::int32_t>(m.header.stamp.sec));
  w.put(m.header.stamp.nsec);
  w.put(static_cast<std::uint32_t>(m.header.frame_id.size() + 1));
  w.raw(m.header.frame_id);
  w.b.push_back(0);
  w.put(m.status);
  w.put(m.service);
  w.put(m.latitude);
  w.put(m.longitude);
  w.put(m.altitude);
  for (const double v : m.position_covariance) w.put(v);
  w.put(m.position_covariance_type);
  return w.b;
}

TEST(RosMessages, CdrNavSatFixBytesBothEndiannesses) {
  const NavSatFix m = sample_fix();
  Bytes little = cdr_fix_bytes(m, false);
  ASSERT_EQ(little.size(), 125U);  // 4 + 16 header + status 1 + pad 1 + service 2 + pad 4 + 12 doubles + 1
  EXPECT_EQ(little[20], 0x02);     // status
  EXPECT_EQ(little[21], 0x00);
  EXPECT_EQ(little[22], 0x05);  // service 0x0105
  EXPECT_EQ(little[23], 0x01);
  const Bytes encoded = encode(m, Serialization::kCdr);
  ASSERT_EQ(encoded.size(), 128U);  // padded to a multiple of 4
  little.resize(128, 0);
  EXPECT_EQ(encoded, little);
  EXPECT_TRUE(same(decode_nav_sat_fix(cdr_fix_bytes(m, true), Serialization::kCdr), without_seq(m)));
  // ROS 1: packed.
  EXPECT_EQ(encode(m, Serialization::kRos1).size(), 4U + 8 + 4 + 3 + 1 + 2 + 3 * 8 + 9 * 8 + 1);  // 119
}

TEST(RosMessages, BadInputThrowsInputError) {
  auto throws_with = [](const std::function<void()>& f, const std::string& needle) {
    try {
      f();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      return;
    }
    ADD_FAILURE() << "no InputError, expected \"" << needle << "\"";
  };
  // ROS 1 PointCloud2 without fields and frame: the data count is at byte 4+8+4 + 4+4 + 4 + 1+4+4 = 37.
  PointCloud2 cloud;
  cloud.data = {1, 2, 3};
  Bytes bytes = encode(cloud, Serialization::kRos1);
  ASSERT_EQ(bytes.size(), 37U + 4 + 3 + 1);
  std::fill(bytes.begin() + 37, bytes.begin() + 41, 0xff);
  throws_with(
      [&] { decode_point_cloud2(bytes, Serialization::kRos1); },
      "sensor_msgs/PointCloud2: an array of 4294967295 elements at byte 37 cannot fit in the 4 bytes left");
  // A corrupt string length.
  bytes = encode(cloud, Serialization::kRos1);
  bytes[15] = 0x7f;
  throws_with([&] { decode_point_cloud2(bytes, Serialization::kRos1); },
              "sensor_msgs/PointCloud2: truncated at byte");
  // A huge packet count.
  bytes = encode(sample_scan(1), Serialization::kCdr);
  std::fill(bytes.begin() + 28, bytes.begin() + 32, 0xff);
  throws_with([&] { decode_velodyne_scan(bytes, Serialization::kCdr); }, "cannot fit");
  // Truncation message with the exact positions.
  bytes = encode(sample_imu("imu"), Serialization::kRos1);
  throws_with([&] { decode_imu(std::span(bytes).first(100), Serialization::kRos1); },
              "sensor_msgs/Imu: truncated at byte 107 of 100");  // the double at 99..107
  // Left-over bytes: none allowed in ROS 1, at most the 3 of padding in CDR.
  bytes.push_back(0);
  throws_with([&] { decode_imu(bytes, Serialization::kRos1); },
              "1 bytes left over after the message ends at byte 315");
  bytes = encode(sample_imu("imu"), Serialization::kCdr);
  bytes.insert(bytes.end(), 3, 0);
  EXPECT_NO_THROW(decode_imu(bytes, Serialization::kCdr));
  bytes.push_back(0);
  throws_with([&] { decode_imu(bytes, Serialization::kCdr); }, "4 bytes left over");
  // Other encapsulations (XCDR2, parameter lists) are not ROS 2's plain CDR.
  bytes = encode(sample_imu("imu"), Serialization::kCdr);
  bytes[1] = 0x07;
  throws_with([&] { decode_imu(bytes, Serialization::kCdr); }, "unsupported CDR encapsulation 0x0007");
  // A CDR string without its NUL.
  bytes = encode(sample_imu("imu"), Serialization::kCdr);
  bytes[19] = 'x';  // "imu\0" at 16..20, its length at 12
  throws_with([&] { decode_imu(bytes, Serialization::kCdr); },
              "sensor_msgs/Imu: string at byte 12 lacks its NUL");
  // Stamps the serialization cannot hold.
  Imu imu = sample_imu("imu");
  imu.header.stamp.sec = -1;
  throws_with([&] { encode(imu, Serialization::kRos1); }, "stamp sec -1 does not fit uint32");
  EXPECT_EQ(decode_imu(encode(imu, Serialization::kCdr), Serialization::kCdr).header.stamp.sec, -1);
  imu.header.stamp.sec = std::int64_t{1} << 31;
  throws_with([&] { encode(imu, Serialization::kCdr); }, "does not fit int32");
  EXPECT_EQ(decode_imu(encode(imu, Serialization::kRos1), Serialization::kRos1).header.stamp.sec,
            imu.header.stamp.sec);
}

TEST(RosMessages, TimeFromSeconds) {
  EXPECT_TRUE(same(Time::from_seconds(1.5), {1, 500'000'000}));
  EXPECT_TRUE(same(Time::from_seconds(0.0), {0, 0}));
  EXPECT_TRUE(same(Time::from_seconds(-0.25), {-1, 750'000'000}));
  EXPECT_TRUE(same(Time::from_seconds(2.9999999999), {3, 0}));
  const Time t = Time::from_seconds(1673400471.837873222);
  EXPECT_EQ(t.sec, 1673400471);
  EXPECT_NEAR(static_cast<double>(t.nsec), 837873222.0, 300.0);  // a double holds ~0.24 us at this magnitude
  EXPECT_EQ(Time::from_seconds(t.seconds()).nsec, t.nsec);
  EXPECT_THROW(Time::from_seconds(std::nan("")), InputError);
  EXPECT_THROW(Time::from_seconds(1e300), InputError);
}

// ---- real data: a rosbag2 recording of a VLP-16 by tier4/nebula (4 velodyne_msgs/msg/VelodyneScan) ----

std::vector<Bytes> read_blobs(const std::filesystem::path& db3) {
  sqlite3* db = nullptr;
  const std::string uri = "file:" + db3.string() + "?immutable=1";  // the folder is read-only
  std::vector<Bytes> out;
  if (sqlite3_open_v2(uri.c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) != SQLITE_OK) {
    ADD_FAILURE() << "cannot open " << db3 << ": " << sqlite3_errmsg(db);
    sqlite3_close(db);
    return out;
  }
  sqlite3_stmt* stmt = nullptr;
  const char* sql =
      "SELECT m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
      "WHERE t.type = 'velodyne_msgs/msg/VelodyneScan' ORDER BY m.timestamp";
  if (sqlite3_prepare_v2(db, sql, -1, &stmt, nullptr) == SQLITE_OK) {
    while (sqlite3_step(stmt) == SQLITE_ROW) {
      const auto* data = static_cast<const std::uint8_t*>(sqlite3_column_blob(stmt, 0));
      out.emplace_back(data, data + sqlite3_column_bytes(stmt, 0));
    }
  } else {
    ADD_FAILURE() << sqlite3_errmsg(db);
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return out;
}

TEST(RosMessages, NebulaVelodyneScansDecodeAndReencodeExactly) {
  const auto db3 = kSharedData / "rosbag2" / "nebula_vlp16" / "1673400471837873222_0.db3";
  if (!std::filesystem::exists(db3)) GTEST_SKIP() << "no " << db3;
  const std::vector<Bytes> blobs = read_blobs(db3);
  ASSERT_EQ(blobs.size(), 4U);
  std::vector<std::size_t> counts;
  for (const Bytes& blob : blobs) {
    const VelodyneScan scan = decode_velodyne_scan(blob, Serialization::kCdr);
    EXPECT_EQ(scan.header.frame_id, "velodyne");
    EXPECT_EQ(scan.header.stamp.sec, 1673400471 + (counts.size() == 3 ? 1 : 0));
    counts.push_back(scan.packets.size());
    double previous = 0.0;
    for (const VelodynePacket& p : scan.packets) {
      for (std::size_t block = 0; block < 12;
           ++block) {  // 12 firing blocks of 100 bytes, each flagged 0xFFEE
        ASSERT_EQ(p.data[100 * block], 0xFF);
        ASSERT_EQ(p.data[100 * block + 1], 0xEE);
      }
      EXPECT_EQ(p.data[1205], 0x22);  // factory byte: VLP-16
      EXPECT_GE(p.stamp.seconds(), previous);
      previous = p.stamp.seconds();
    }
    EXPECT_TRUE(same(scan.header.stamp, scan.packets.front().stamp));
    EXPECT_EQ(encode(scan, Serialization::kCdr), blob);  // including Fast DDS's 2 bytes of end padding
  }
  EXPECT_EQ(counts, (std::vector<std::size_t>{151, 151, 151, 150}));
}

}  // namespace
}  // namespace perennial::sensor::recording
