#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/pcd_io.hpp"

namespace perennial::sensor {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_" + name);
}

TEST(VelodynePcd, RevolutionRoundTripsThroughBinaryPcd) {
  LidarRevolution rev;
  for (int i = 0; i < 100; ++i) {
    LidarPoint p;
    p.x = 0.5f * static_cast<float>(i), p.y = -1.25f, p.z = 0.125f * static_cast<float>(i % 7);
    p.intensity = static_cast<std::uint8_t>(i * 2);
    p.ring = static_cast<std::uint8_t>(i % 16);
    p.time = 1673400471.123456 + i * 2.304e-6;
    rev.points.push_back(p);
  }
  const auto file = temp_path("rev.pcd");
  write_revolution_pcd(file, rev);
  const PcdCloud cloud = read_pcd(file);
  ASSERT_EQ(cloud.size(), 100u);
  EXPECT_EQ(cloud.field_names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "time"}));
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(cloud.field("x")[i], rev.points[i].x);
    EXPECT_EQ(cloud.field("z")[i], rev.points[i].z);
    EXPECT_EQ(cloud.field("intensity")[i], rev.points[i].intensity);
    EXPECT_EQ(cloud.field("ring")[i], rev.points[i].ring);
    EXPECT_EQ(cloud.field("time")[i], rev.points[i].time);  // DOUBLE: absolute time kept exactly
  }
  std::filesystem::remove(file);
}

TEST(VelodynePcd, ReadsAsciiWithCountsAndIntegerTypes) {
  const auto file = temp_path("ascii.pcd");
  std::ofstream(file)
      << "# comment\nVERSION 0.7\nFIELDS x rgb n ring\nSIZE 4 4 4 2\nTYPE F U F I\nCOUNT 1 1 2 1\n"
         "WIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n"
         "1.5 255 0.1 0.2 -3\n-2 7 0.3 0.4 12\n";
  const PcdCloud c = read_pcd(file);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_EQ(c.field_names, (std::vector<std::string>{"x", "rgb", "n_0", "n_1", "ring"}));
  EXPECT_DOUBLE_EQ(c.field("x")[1], -2.0);
  EXPECT_DOUBLE_EQ(c.field("n_1")[0], 0.2);
  EXPECT_DOUBLE_EQ(c.field("ring")[0], -3.0);
  EXPECT_THROW((void)c.field("missing"), InputError);
  std::filesystem::remove(file);
}

TEST(VelodynePcd, BadFilesAreRejectedWithTheFileName) {
  const std::string header =
      "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"cut.pcd", header + "DATA binary\n" + std::string(12, '\0')},  // 3 points need 24 bytes
      {"ascii_cut.pcd", header + "DATA ascii\n1 2\n3 4\n5\n"},
      {"compressed.pcd", header + "DATA binary_compressed\n"},
      {"badsize.pcd", "FIELDS x\nSIZE 3\nTYPE F\nWIDTH 1\nHEIGHT 1\nDATA ascii\n1\n"},
      {"nodata.pcd", header},
  };
  for (const auto& [name, text] : cases) {
    const auto file = temp_path(name);
    std::ofstream(file, std::ios::binary) << text;
    try {
      (void)read_pcd(file);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
    }
    std::filesystem::remove(file);
  }
}

// Found by fuzzing (fuzz_pcd): COUNT 18888888888888888 made the reader name that many columns (a timeout);
// a huge POINTS reserved that many values. Counts are now bounded by the bytes left in the file.
TEST(VelodynePcd, CountsBeyondTheFileAreRejectedBeforeAllocating) {
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"count.pcd",
       "FIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 18888888888888888 1\nWIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA "
       "ascii\n1 2\n",
       "field 'x' has COUNT 18888888888888888, more than the 4 bytes of data"},
      {"points.pcd", "FIELDS x\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 1000000000000\nHEIGHT 1\nDATA binary\n1234",
       "POINTS 1000000000000 of 4 bytes or more do not fit in the 4 bytes of data"},
      {"overflow.pcd",
       "FIELDS x\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 4294967296\nHEIGHT 4294967296\nDATA ascii\n1\n",
       "WIDTH x HEIGHT overflows"},
  };
  for (const auto& [name, text, part] : cases) {
    const auto file = temp_path(name);
    std::ofstream(file, std::ios::binary) << text;
    try {
      (void)read_pcd(file);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(file.string() + ": line "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
    std::filesystem::remove(file);
  }
  EXPECT_THROW((void)read_pcd("/dev/zero"), InputError);  // not a regular file
}

}  // namespace
}  // namespace perennial::sensor
