// sensor_msgs/PointCloud2 -> LidarRevolution: clouds built here in the layouts the Velodyne, Ouster, Hesai
// and Livox ROS drivers publish, their per-point times, byte orders, organized clouds, no-returns, errors.
#include "perennial/sensor/recording/point_cloud_revolution.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::sensor::recording {
namespace {

using F = PointField;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kStamp = 1700000000.5;

std::size_t size_of(std::uint8_t type) {
  return type == F::kFloat64 ? 8 : (type == F::kInt8 || type == F::kUint8) ? 1 : (type <= F::kUint16 ? 2 : 4);
}

// Writes v as `type` at p, in the cloud's byte order.
void put(std::uint8_t* p, std::uint8_t type, double v, bool big_endian) {
  std::uint8_t b[8];
  const auto store = [&b]<typename T>(T x) { std::memcpy(b, &x, sizeof x); };
  switch (type) {
    case F::kInt8:
      store(static_cast<std::int8_t>(v));
      break;
    case F::kUint8:
      store(static_cast<std::uint8_t>(v));
      break;
    case F::kInt16:
      store(static_cast<std::int16_t>(v));
      break;
    case F::kUint16:
      store(static_cast<std::uint16_t>(v));
      break;
    case F::kInt32:
      store(static_cast<std::int32_t>(v));
      break;
    case F::kUint32:
      store(static_cast<std::uint32_t>(v));
      break;
    case F::kFloat32:
      store(static_cast<float>(v));
      break;
    default:
      store(v);
      break;
  }
  const std::size_t n = size_of(type);
  if (big_endian) std::reverse(b, b + n);  // the test host is little-endian, as every supported one
  std::memcpy(p, b, n);
}

// A cloud of `values` (one row of values per point, in the order of `fields`), height x width row-major,
// each row padded by `row_padding` bytes.
PointCloud2 make_cloud(const std::vector<PointField>& fields, std::uint32_t point_step,
                       const std::vector<std::vector<double>>& values, bool big_endian = false,
                       std::uint32_t height = 1, std::uint32_t row_padding = 0) {
  PointCloud2 c;
  c.header.stamp = {1700000000, 500000000};
  c.header.frame_id = "lidar";
  c.height = height;
  c.width = static_cast<std::uint32_t>(values.size()) / height;
  c.fields = fields;
  c.is_bigendian = big_endian;
  c.point_step = point_step;
  c.row_step = c.width * point_step + row_padding;
  c.data.assign(static_cast<std::size_t>(c.row_step) * height, 0xAB);  // padding bytes are not zeros
  for (std::size_t k = 0; k < values.size(); ++k) {
    std::uint8_t* p = c.data.data() + (k / c.width) * c.row_step + (k % c.width) * point_step;
    for (std::size_t f = 0; f < fields.size(); ++f)
      put(p + fields[f].offset, fields[f].datatype, values[k][f], big_endian);
  }
  c.is_dense = false;
  return c;
}

// The ROS velodyne driver (velodyne_pointcloud PointcloudXYZIRT): fields packed one after the other.
const std::vector<PointField> kVelodyne = {{"x", 0, F::kFloat32, 1},    {"y", 4, F::kFloat32, 1},
                                           {"z", 8, F::kFloat32, 1},    {"intensity", 12, F::kFloat32, 1},
                                           {"ring", 16, F::kUint16, 1}, {"time", 18, F::kFloat32, 1}};
// x y z intensity ring time; the stamp is the last packet's, so offsets are negative.
const std::vector<std::vector<double>> kVelodynePoints = {{1.0, 0.0, 0.0, 10.0, 0.0, -0.1},
                                                          {0.0, -2.0, 0.0, 20.4, 3.0, -0.075},
                                                          {0.0, 3.0, 0.0, 254.6, 15.0, -0.05},
                                                          {1.0, 0.0, 1.0, 300.0, 7.0, 0.0}};

void expect_velodyne(const PointCloudRevolution& r) {
  ASSERT_EQ(r.revolution.points.size(), 4u);
  EXPECT_TRUE(r.per_point_time);
  EXPECT_EQ(r.time_reference, PointTimeReference::kRelative);
  EXPECT_EQ(r.time_field, "time");
  EXPECT_EQ(r.time_unit_s, 1.0);
  const auto& p = r.revolution.points;
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(p[k].x, static_cast<float>(kVelodynePoints[k][0])) << k;
    EXPECT_EQ(p[k].y, static_cast<float>(kVelodynePoints[k][1])) << k;
    EXPECT_EQ(p[k].z, static_cast<float>(kVelodynePoints[k][2])) << k;
    EXPECT_EQ(p[k].ring, kVelodynePoints[k][4]) << k;
    EXPECT_EQ(p[k].laser_id, p[k].ring) << k;
    EXPECT_EQ(p[k].time, kStamp + static_cast<double>(static_cast<float>(kVelodynePoints[k][5]))) << k;
  }
  EXPECT_EQ(p[0].intensity, 10);
  EXPECT_EQ(p[1].intensity, 20);
  EXPECT_EQ(p[2].intensity, 255);  // rounded
  EXPECT_EQ(p[3].intensity, 255);  // clamped
  // Velodyne azimuth: clockwise from +x seen from above, so -y (right) is 90 deg.
  EXPECT_FLOAT_EQ(p[0].azimuth, 0.0f);
  EXPECT_FLOAT_EQ(p[1].azimuth, static_cast<float>(std::numbers::pi / 2));
  EXPECT_FLOAT_EQ(p[2].azimuth, static_cast<float>(3 * std::numbers::pi / 2));
  EXPECT_FLOAT_EQ(p[1].distance, 2.0f);
  EXPECT_FLOAT_EQ(p[3].distance, static_cast<float>(std::sqrt(2.0)));
  EXPECT_FLOAT_EQ(p[3].elevation, static_cast<float>(std::numbers::pi / 4));
  EXPECT_FLOAT_EQ(p[0].elevation, 0.0f);
  const LidarRevolution& rev = r.revolution;
  EXPECT_EQ(rev.start_time, p[0].time);
  EXPECT_EQ(rev.first_return_time, p[0].time);
  EXPECT_EQ(rev.end_time, kStamp);
  EXPECT_EQ(rev.last_return_time, kStamp);
  EXPECT_EQ(rev.returns, 4u);
  EXPECT_TRUE(rev.complete);
}

TEST(PointCloudRevolution, VelodyneDriverCloud) {
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(kVelodyne, 22, kVelodynePoints), 7);
  expect_velodyne(r);
  EXPECT_EQ(r.revolution.index, 7u);
  EXPECT_EQ(r.skipped_points, 0u);
  // The PCL point type of the same driver (velodyne_pcl::PointXYZIRT): 16-byte x y z, 32-byte points.
  std::vector<PointField> pcl = kVelodyne;
  pcl[3].offset = 16, pcl[4].offset = 20, pcl[5].offset = 24;
  expect_velodyne(point_cloud_revolution(make_cloud(pcl, 32, kVelodynePoints)));
}

TEST(PointCloudRevolution, BigEndianCloudReadsTheSame) {
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(kVelodyne, 22, kVelodynePoints, true));
  expect_velodyne(r);
}

TEST(PointCloudRevolution, OusterDriverOrganizedCloud) {
  // ouster_ros::Point, 48 bytes: x y z + padding, intensity (photon count), t [ns from the stamp],
  // reflectivity, ring, ambient, range.
  const std::vector<PointField> fields = {
      {"x", 0, F::kFloat32, 1},          {"y", 4, F::kFloat32, 1},       {"z", 8, F::kFloat32, 1},
      {"intensity", 16, F::kFloat32, 1}, {"t", 20, F::kUint32, 1},       {"reflectivity", 24, F::kUint16, 1},
      {"ring", 26, F::kUint16, 1},       {"ambient", 28, F::kUint16, 1}, {"range", 32, F::kUint32, 1}};
  // 2 rings x 3 columns, row after row (ring 0 first); one no-return, which Ouster writes as 0, 0, 0.
  std::vector<std::vector<double>> v;
  for (int ring = 0; ring < 2; ++ring)
    for (int col = 0; col < 3; ++col) {
      const bool none = ring == 1 && col == 1;
      v.push_back({none ? 0.0 : 5.0 + col, none ? 0.0 : 0.5 * ring, none ? 0.0 : -1.0, 1500.0,
                   col * 49'999'872.0, 37.0 + ring, static_cast<double>(ring), 100.0, 5000.0});
    }
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(fields, 48, v, false, 2, 16));
  ASSERT_EQ(r.revolution.points.size(), 5u);
  EXPECT_EQ(r.skipped_points, 1u);
  EXPECT_TRUE(r.per_point_time);
  EXPECT_EQ(r.time_reference, PointTimeReference::kRelative);
  EXPECT_EQ(r.time_field, "t");
  EXPECT_EQ(r.time_unit_s, 1e-9);
  const auto& p = r.revolution.points;
  const int cols[] = {0, 1, 2, 0, 2};
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(p[k].ring, k < 3 ? 0 : 1) << k;
    EXPECT_EQ(p[k].x, 5.0f + static_cast<float>(cols[k])) << k;
    EXPECT_EQ(p[k].intensity, k < 3 ? 37 : 38) << k;  // reflectivity, not the photon count
    EXPECT_NEAR(p[k].time, kStamp + cols[k] * 0.049999872, 1e-6) << k;
  }
  EXPECT_NEAR(r.revolution.start_time, kStamp, 1e-6);
  EXPECT_NEAR(r.revolution.end_time, kStamp + 0.099999744, 1e-6);
  // Older driver versions: ring uint8.
  std::vector<PointField> old = fields;
  old[6].datatype = F::kUint8;
  const PointCloudRevolution o = point_cloud_revolution(make_cloud(old, 48, v, false, 2, 16));
  ASSERT_EQ(o.revolution.points.size(), 5u);
  EXPECT_EQ(o.revolution.points[4].ring, 1);
}

const std::vector<PointField> kHesai = {{"x", 0, F::kFloat32, 1},          {"y", 4, F::kFloat32, 1},
                                        {"z", 8, F::kFloat32, 1},          {"intensity", 16, F::kFloat32, 1},
                                        {"timestamp", 24, F::kFloat64, 1}, {"ring", 32, F::kUint16, 1}};

std::vector<std::vector<double>> hesai_points(double t0, double step) {
  std::vector<std::vector<double>> v;
  for (int k = 0; k < 10; ++k)
    v.push_back(
        {std::cos(0.6 * k), std::sin(0.6 * k), 0.1 * k, 12.0, t0 + step * k, static_cast<double>(k % 4)});
  return v;
}

TEST(PointCloudRevolution, HesaiDriverCloudWithAbsoluteTimes) {
  // HesaiLidar ROS PointXYZIT, 48 bytes: timestamp float64 absolute seconds.
  const auto v = hesai_points(1700000000.4, 0.01);
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(kHesai, 48, v));
  ASSERT_EQ(r.revolution.points.size(), 10u);
  EXPECT_EQ(r.time_reference, PointTimeReference::kAbsolute);
  EXPECT_EQ(r.time_field, "timestamp");
  for (std::size_t k = 0; k < 10; ++k) {
    EXPECT_EQ(r.revolution.points[k].time, v[k][4]) << k;
    EXPECT_EQ(r.revolution.points[k].ring, k % 4) << k;
    EXPECT_EQ(r.revolution.points[k].intensity, 12) << k;
  }
  EXPECT_EQ(r.revolution.start_time, v.front()[4]);
  EXPECT_EQ(r.revolution.end_time, v.back()[4]);
  // A sensor on its own clock (seconds since it started): the sweep keeps its timing, from the stamp.
  const auto own = hesai_points(12345.0, 0.01);
  const PointCloudRevolution o = point_cloud_revolution(make_cloud(kHesai, 48, own));
  EXPECT_TRUE(o.per_point_time);
  EXPECT_EQ(o.time_reference, PointTimeReference::kOtherClock);
  EXPECT_EQ(o.revolution.start_time, kStamp);
  for (std::size_t k = 0; k < 10; ++k)
    EXPECT_NEAR(o.revolution.points[k].time - kStamp, 0.01 * static_cast<double>(k), 1e-6)
        << k;  // a double holds UNIX time to 0.24 us
  // Times spanning 450 s (or 4.5e11 s, read as seconds) are not one sweep's: not used, said so, every point
  // at the stamp.
  const PointCloudRevolution bad = point_cloud_revolution(make_cloud(kHesai, 48, hesai_points(5e10, 5e10)));
  EXPECT_FALSE(bad.per_point_time);
  EXPECT_EQ(bad.time_reference, PointTimeReference::kNone);
  EXPECT_EQ(bad.time_field, "");
  EXPECT_NE(bad.time_note.find("field 'timestamp' holds 50000000000 .. 500000000000: neither"),
            std::string::npos)
      << bad.time_note;
  for (const LidarPoint& p : bad.revolution.points) EXPECT_EQ(p.time, kStamp);
}

TEST(PointCloudRevolution, LivoxTimesInNanoseconds) {
  // livox_ros_driver2: timestamp float64 absolute nanoseconds; x y z float32, reflectivity float32, line.
  const std::vector<PointField> fields = {{"x", 0, F::kFloat32, 1},         {"y", 4, F::kFloat32, 1},
                                          {"z", 8, F::kFloat32, 1},         {"intensity", 12, F::kFloat32, 1},
                                          {"tag", 16, F::kUint8, 1},        {"line", 17, F::kUint8, 1},
                                          {"timestamp", 18, F::kFloat64, 1}};
  std::vector<std::vector<double>> v;
  for (int k = 0; k < 5; ++k)
    v.push_back({10.0, 1.0 * k, 0.0, 80.0, 0.0, static_cast<double>(k % 4), 1700000000.45e9 + 2e7 * k});
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(fields, 26, v));
  EXPECT_EQ(r.time_reference, PointTimeReference::kAbsolute);
  EXPECT_EQ(r.time_unit_s, 1e-9);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(r.revolution.points[k].time, 1700000000.45 + 0.02 * static_cast<double>(k), 1e-6) << k;
    EXPECT_EQ(r.revolution.points[k].ring, k % 4) << k;
  }
  // offset_time uint32 ns from the stamp.
  const std::vector<PointField> offset = {{"x", 0, F::kFloat32, 1},
                                          {"y", 4, F::kFloat32, 1},
                                          {"z", 8, F::kFloat32, 1},
                                          {"offset_time", 12, F::kUint32, 1}};
  const PointCloudRevolution o =
      point_cloud_revolution(make_cloud(offset, 16, {{1, 2, 3, 0}, {1, 2, 4, 3e6}}));
  EXPECT_EQ(o.time_reference, PointTimeReference::kRelative);
  EXPECT_NEAR(o.revolution.points[1].time, kStamp + 0.003, 1e-6);
}

TEST(PointCloudRevolution, NoTimeFieldGivesTheHeaderStamp) {
  const std::vector<PointField> xyz = {
      {"x", 0, F::kFloat64, 1}, {"y", 8, F::kFloat64, 1}, {"z", 16, F::kFloat64, 1}};
  const PointCloudRevolution r =
      point_cloud_revolution(make_cloud(xyz, 24, {{1.0, 2.0, 3.0}, {-4.0, 5.0, 6.0}}));
  ASSERT_EQ(r.revolution.points.size(), 2u);
  EXPECT_FALSE(r.per_point_time);
  EXPECT_EQ(r.time_reference, PointTimeReference::kNone);
  EXPECT_EQ(r.time_note, "");
  EXPECT_EQ(r.revolution.start_time, kStamp);
  EXPECT_EQ(r.revolution.end_time, kStamp);
  EXPECT_EQ(r.revolution.points[1].x, -4.0f);
  EXPECT_EQ(r.revolution.points[0].ring, 0);
  EXPECT_EQ(r.revolution.points[0].intensity, 0);
  // An empty cloud: no points, the stamp.
  const PointCloudRevolution e = point_cloud_revolution(make_cloud(kVelodyne, 22, {}));
  EXPECT_TRUE(e.revolution.points.empty());
  EXPECT_EQ(e.revolution.start_time, kStamp);
  EXPECT_TRUE(e.per_point_time);
}

TEST(PointCloudRevolution, NaNPointsAreSkipped) {
  auto v = kVelodynePoints;
  v.insert(v.begin() + 1, {kNaN, kNaN, kNaN, 0.0, 2.0, -0.09});
  v.push_back({std::numeric_limits<double>::infinity(), 1.0, 1.0, 0.0, 9.0, 0.0});
  v.push_back({1.0, 1.0, 1.0, 0.0, 9.0, kNaN});  // a time that is NaN
  const PointCloudRevolution r = point_cloud_revolution(make_cloud(kVelodyne, 22, v));
  EXPECT_EQ(r.skipped_points, 3u);
  expect_velodyne(r);
}

TEST(PointCloudRevolution, EveryPointFieldTypeIsRead) {
  for (std::uint8_t type = F::kInt8; type <= F::kFloat64; ++type) {
    const std::vector<PointField> fields = {{"x", 0, F::kFloat32, 1},
                                            {"y", 4, F::kFloat32, 1},
                                            {"z", 8, F::kFloat32, 1},
                                            {"intensity", 16, type, 1},
                                            {"ring", 24, type, 1}};
    const bool is_signed = type == F::kInt8 || type == F::kInt16 || type == F::kInt32 || type >= F::kFloat32;
    for (const bool big : {false, true}) {
      const PointCloudRevolution r = point_cloud_revolution(
          make_cloud(fields, 32, {{1, 1, 1, 100, 42}, {1, 2, 1, is_signed ? -5.0 : 0.0, 7}}, big));
      ASSERT_EQ(r.revolution.points.size(), 2u) << int{type};
      EXPECT_EQ(r.revolution.points[0].intensity, 100) << int{type} << big;
      EXPECT_EQ(r.revolution.points[0].ring, 42) << int{type} << big;
      EXPECT_EQ(r.revolution.points[1].intensity, 0) << int{type} << big;  // negative: clamped
      EXPECT_EQ(r.revolution.points[1].ring, 7) << int{type} << big;
    }
  }
}

std::string error_of(const PointCloud2& c) {
  try {
    (void)point_cloud_revolution(c);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PointCloudRevolution, BadCloudsAreClearErrors) {
  const std::string where = "sensor_msgs/PointCloud2 at 1700000000.500000 (frame 'lidar'): ";
  const std::vector<PointField> no_z = {
      {"x", 0, F::kFloat32, 1}, {"y", 4, F::kFloat32, 1}, {"intensity", 8, F::kFloat32, 1}};
  EXPECT_EQ(error_of(make_cloud(no_z, 12, {{1, 2, 3}})),
            where + "no field 'z' (fields: x, y, intensity); x, y and z are needed");
  std::vector<PointField> f = kVelodyne;
  f[0].datatype = F::kUint16;
  EXPECT_EQ(error_of(make_cloud(f, 22, kVelodynePoints)),
            where + "field 'x' is uint16; x, y and z must be float32 or float64");
  f = kVelodyne;
  f[5].offset = 20;  // a float32 at 20 in 22-byte points
  PointCloud2 c = make_cloud(kVelodyne, 22, kVelodynePoints);
  c.fields = f;
  EXPECT_EQ(error_of(c), where + "field 'time' (float32 at offset 20) does not fit in point_step 22");
  c = make_cloud(kVelodyne, 22, kVelodynePoints);
  c.fields[4].datatype = 9;
  EXPECT_EQ(error_of(c), where + "field 'ring' has datatype 9, not a PointField type");
  c = make_cloud(kVelodyne, 22, kVelodynePoints);
  c.data.resize(80);
  EXPECT_EQ(error_of(c), where + "80 bytes of data; 1 x 4 points of 22 bytes (row_step 88) need 88");
  c = make_cloud(kVelodyne, 22, kVelodynePoints, false, 2);
  c.row_step = 40;
  EXPECT_EQ(error_of(c), where + "row_step 40 is less than width 2 x point_step 22");
  c = make_cloud(kVelodyne, 22, kVelodynePoints);
  c.point_step = 0;
  EXPECT_NE(error_of(c).find("does not fit in point_step 0"), std::string::npos) << error_of(c);
  // A single row may leave row_step 0.
  c = make_cloud(kVelodyne, 22, kVelodynePoints);
  c.row_step = 0;
  expect_velodyne(point_cloud_revolution(c));
}

}  // namespace
}  // namespace perennial::sensor::recording
