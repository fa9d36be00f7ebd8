#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <unistd.h>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"

namespace perennial::sensor {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_" + name);
}

std::string run(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return out;
  char buffer[512];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  ::pclose(pipe);
  return out;
}

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_sequences(const std::filesystem::path& file, int count, double t0) {
  Vlp16PcapWriter writer(file);
  std::array<float, 16> range{};
  std::array<std::uint8_t, 16> intensity{};
  for (int i = 0; i < 16; ++i) {
    range[i] = 10.0f + 0.5f * static_cast<float>(i);
    intensity[i] = static_cast<std::uint8_t>(10 * i);
  }
  for (int s = 0; s < count; ++s)
    writer.add_firing_sequence(t0 + s * vlp16::kSequencePeriod_s, std::fmod(0.2 * s, 360.0), range, intensity);
}

TEST(VelodynePcapWriter, CountsFullAndPartialPackets) {
  const auto file = temp_path("writer_count.pcap");
  {
    Vlp16PcapWriter writer(file);
    const std::array<float, 16> range{};
    const std::array<std::uint8_t, 16> intensity{};
    for (int s = 0; s < 50; ++s) writer.add_firing_sequence(1.0 + s * 55.296e-6, 0.2 * s, range, intensity);
    EXPECT_EQ(writer.packets_written(), 2u);  // 48 sequences make two packets, 2 wait
    writer.close();
    EXPECT_EQ(writer.packets_written(), 3u);  // the partial one flushed
  }
  // pcap global header 24 + 3 x (record header 16 + frame 42 + 1206)
  EXPECT_EQ(std::filesystem::file_size(file), 24u + 3u * (16u + 42u + 1206u));
  std::filesystem::remove(file);
}

TEST(VelodynePcapWriter, BytesFollowTheVlp16Layout) {
  const auto file = temp_path("writer_bytes.pcap");
  const double t0 = 1673400471.5;  // 01:27:51.5 past the hour 01
  write_sequences(file, 24, t0);
  const auto bytes = read_bytes(file);
  ASSERT_EQ(bytes.size(), 24u + 16u + 42u + 1206u);
  const std::uint8_t* frame = bytes.data() + 24 + 16;
  // IPv4 total length 1234 and UDP length 1214, big-endian; ports 2368.
  EXPECT_EQ((frame[16] << 8) | frame[17], 1234);
  EXPECT_EQ((frame[38] << 8) | frame[39], 1214);
  EXPECT_EQ((frame[34] << 8) | frame[35], 2368);
  EXPECT_EQ((frame[36] << 8) | frame[37], 2368);
  // The IP header checksum verifies: the one's-complement sum of the header is 0xFFFF.
  std::uint32_t sum = 0;
  for (int i = 14; i < 34; i += 2) sum += static_cast<std::uint32_t>((frame[i] << 8) | frame[i + 1]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  EXPECT_EQ(sum, 0xFFFFu);
  const std::uint8_t* payload = frame + 42;
  EXPECT_EQ(payload[0], 0xFF);
  EXPECT_EQ(payload[1], 0xEE);
  EXPECT_EQ(vlp16::read_u16(payload + 100 + 2), 40);          // block 1 azimuth = sequence 2 = 0.4 deg
  EXPECT_EQ(vlp16::read_u16(payload + 4 + 3 * 3), 5750);      // laser 3: 11.5 m / 2 mm
  EXPECT_EQ(payload[4 + 3 * 3 + 2], 30);                       // its intensity
  EXPECT_EQ(vlp16::read_u16(payload + 4 + 3 * (16 + 3)), 5750);  // same laser, second sequence
  EXPECT_EQ(vlp16::read_u32(payload + 1200), 27u * 60'000'000u + 51'500'000u);
  EXPECT_EQ(payload[1204], 0x37);
  EXPECT_EQ(payload[1205], 0x22);
  std::filesystem::remove(file);
}

TEST(VelodynePcapWriter, EncoderRoundsDistancesAndDropsOutOfRange) {
  std::array<FiringSequence, 1> seq{};
  seq[0].azimuth_deg = 359.996;  // rounds to 36000 -> wraps to 0
  seq[0].range_m[0] = 1.0049f;   // 502.45 counts -> 502
  seq[0].range_m[1] = 1.0051f;   // 502.55 -> 503
  seq[0].range_m[2] = 131.0f;    // beyond 130 m: no return
  const auto p = encode_vlp16_packet(seq, 0);
  EXPECT_EQ(vlp16::read_u16(p.data() + 2), 0);
  EXPECT_EQ(vlp16::read_u16(p.data() + 4), 502);
  EXPECT_EQ(vlp16::read_u16(p.data() + 7), 503);
  EXPECT_EQ(vlp16::read_u16(p.data() + 10), 0);
  // Padding blocks keep the flag and advance their azimuth.
  EXPECT_EQ(vlp16::read_u16(p.data() + 1100), vlp16::kBlockFlag);
  EXPECT_GT(vlp16::read_u16(p.data() + 1100 + 2), 0);
}

TEST(VelodynePcapWriter, TcpdumpReadsTheFile) {
  if (std::system("command -v tcpdump > /dev/null 2>&1") != 0) GTEST_SKIP() << "tcpdump not installed";
  const auto file = temp_path("writer_tcpdump.pcap");
  write_sequences(file, 24 * 3, 1673400000.25);
  const std::string out = run("tcpdump -r " + file.string() + " -nn 2>/dev/null");
  std::size_t lines = 0;
  const std::string expected = "IP 192.168.1.201.2368 > 255.255.255.255.2368: UDP, length 1206";
  for (std::size_t pos = out.find(expected); pos != std::string::npos; pos = out.find(expected, pos + 1)) ++lines;
  EXPECT_EQ(lines, 3u) << out;
  std::filesystem::remove(file);
}

TEST(VelodynePcapWriter, UnwritablePathThrowsNamingTheFile) {
  const std::filesystem::path file = "/nonexistent_dir_perennial/out.pcap";
  try {
    Vlp16PcapWriter writer(file);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perennial::sensor
