// Odd recordings: each is either a clear perennial::InputError naming file and packet, or a documented,
// counted recovery (Vlp16PcapOptions::strict chooses for packets that are merely not VLP-16 data).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {
namespace {

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_" + name);
}

constexpr double kT0 = 1700000000.0;

// Packet k of a steady 10 Hz spin.
Vlp16Payload spin_packet(int k) {
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) {
    seq[s].azimuth_deg = std::fmod(0.199 * (24 * k + s), 360.0);
    seq[s].range_m.fill(5.0f);
  }
  const auto us = static_cast<std::uint32_t>(
      std::llround(std::fmod(kT0 + k * 24 * vlp16::kSequencePeriod_s, 3600.0) * 1e6));
  return encode_vlp16_packet(seq, us);
}
double spin_time(int k) { return kT0 + k * 24 * vlp16::kSequencePeriod_s; }

// Message of the InputError that reading `file` throws, or "" when it reads fine.
std::string read_error(const std::filesystem::path& file, const Vlp16PcapOptions& options = {}) {
  try {
    read_vlp16_pcap(file, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(VelodyneBadInput, MissingFileNamesIt) {
  const std::string msg = read_error("/nonexistent/perennial.pcap");
  EXPECT_TRUE(contains(msg, "/nonexistent/perennial.pcap")) << msg;
}

// A recorder killed mid-write leaves the file cut inside its last record: every complete record is used
// (PcapUdpReader warns, naming file and record). A record claiming an impossible length is corruption.
TEST(VelodyneBadInput, CutInsideTheLastRecordKeepsTheCompleteRecords) {
  const auto file = temp_path("truncated.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 3; ++k) w.write(spin_time(k), spin_packet(k));
  }
  const std::uintmax_t record = (std::filesystem::file_size(file) - 24) / 3;   // bytes per record
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 500);  // cut inside record 3
  EXPECT_EQ(read_error(file), "");
  Vlp16PcapReader reader(file);
  while (reader.next()) {
  }
  EXPECT_EQ(reader.stats().data_packets, 2u);
  EXPECT_EQ(reader.stats().records, 2u);
  std::filesystem::resize_file(file, 24 + record + 8);  // cut inside record 2's header
  Vlp16PcapStats stats;
  read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.data_packets, 1u);
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, ImpossibleRecordLengthNamesFileAndPacket) {
  const auto file = temp_path("badlength.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 3; ++k) w.write(spin_time(k), spin_packet(k));
  }
  const std::uintmax_t record = (std::filesystem::file_size(file) - 24) / 3;  // bytes per record
  {
    std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(static_cast<std::streamoff>(24 + record + 8));  // record 2's captured length
    const unsigned char huge[4] = {0xff, 0xff, 0xff, 0x7f};
    f.write(reinterpret_cast<const char*>(huge), 4);
  }
  const std::string msg = read_error(file);
  EXPECT_TRUE(contains(msg, file.string())) << msg;
  EXPECT_TRUE(contains(msg, "packet 2")) << msg;
  std::filesystem::remove(file);
}

// A record time off by hours (a packet far in the future, then normal ones): the odd packet is skipped, the
// drive goes on. Before, every later packet "went back in time" and was dropped.
TEST(VelodyneBadInput, OneCorruptRecordTimeSkipsOnlyThatPacket) {
  const auto file = temp_path("future.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 200; ++k)
      w.write(k == 50 ? spin_time(k) + 86400.0 * 365 : spin_time(k), spin_packet(k));
  }
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.data_packets, 199u);
  EXPECT_EQ(stats.malformed, 1u);
  EXPECT_EQ(stats.time_backwards, 0u);
  ASSERT_FALSE(revs.empty());
  EXPECT_LT(revs.back().points.back().time, spin_time(200));
  // A real jump (the recording resumed two hours later) is kept: the packet after the jump confirms it.
  const auto resumed = temp_path("resumed.pcap");
  {
    UdpPcapWriter w(resumed);
    for (int k = 0; k < 200; ++k) w.write(k >= 50 ? spin_time(k) + 7200.0 : spin_time(k), spin_packet(k));
  }
  read_vlp16_pcap(resumed, {}, &stats);
  EXPECT_EQ(stats.data_packets, 199u);  // the first packet after the jump, unconfirmed then, is skipped
  EXPECT_EQ(stats.time_backwards, 0u);
  std::filesystem::remove(file);
  std::filesystem::remove(resumed);
}

TEST(VelodyneBadInput, OtherModelsAreSkippedAndCountedOrRejectedWhenStrict) {
  const auto file = temp_path("models.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 6; ++k) {
      Vlp16Payload p = spin_packet(k);
      if (k == 2) p[vlp16::kFactoryOffset] = 0x28;  // VLP-32C
      if (k == 4) p[vlp16::kFactoryOffset] = 0x21;  // HDL-32E
      w.write(spin_time(k), p);
    }
  }
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.other_model, 2u);
  EXPECT_EQ(stats.data_packets, 4u);
  EXPECT_EQ(stats.skipped(), 2u);
  Vlp16PcapOptions strict;
  strict.strict = true;
  const std::string msg = read_error(file, strict);
  EXPECT_TRUE(contains(msg, file.string() + ": packet 3: factory byte 0x28")) << msg;
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, PositionPacketsAndWrongSizesAreSkipped) {
  const auto file = temp_path("sizes.pcap");
  {
    UdpPcapWriter w(file);
    w.write(spin_time(0), spin_packet(0));
    UdpEndpoints position;
    position.src_port = position.dst_port = vlp16::kPositionPort;
    w.write(spin_time(0) + 1e-4, std::vector<std::uint8_t>(512, 0), position);  // GPRMC packet on 8308
    w.write(spin_time(1), std::vector<std::uint8_t>(1000, 0));                  // short datagram on 2368
    w.write(spin_time(1) + 1e-4, spin_packet(1));
  }
  Vlp16PcapStats stats;
  read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.records, 4u);
  EXPECT_EQ(stats.other_port, 1u);
  EXPECT_EQ(stats.wrong_size, 1u);
  EXPECT_EQ(stats.data_packets, 2u);
  Vlp16PcapOptions strict;
  strict.strict = true;
  const std::string msg = read_error(file, strict);
  EXPECT_TRUE(contains(msg, "packet 3: payload is not 1206 bytes")) << msg;
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, TimeGoingBackwardsIsSkippedOrRejectedWhenStrict) {
  const auto file = temp_path("backwards.pcap");
  {
    UdpPcapWriter w(file);
    for (int k : {0, 1, 2, 1, 3}) w.write(spin_time(k), spin_packet(k));  // record 4 repeats packet 1
  }
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.time_backwards, 1u);
  EXPECT_EQ(stats.data_packets, 4u);
  ASSERT_EQ(revs.size(), 1u);
  for (std::size_t i = 1; i < revs[0].points.size(); ++i)
    ASSERT_GE(revs[0].points[i].time, revs[0].points[i - 1].time);
  Vlp16PcapOptions strict;
  strict.strict = true;
  const std::string msg = read_error(file, strict);
  EXPECT_TRUE(contains(msg, "packet 4: time goes back by")) << msg;
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, GapEndsTheSweepAsIncomplete) {
  const auto file = temp_path("gap.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 20; ++k)
      if (k < 5 || k > 12) w.write(spin_time(k), spin_packet(k));  // packets 5..12 lost: 10.6 ms
  }
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.gaps, 1u);
  EXPECT_EQ(stats.skipped(), 0u);
  ASSERT_EQ(revs.size(), 2u);
  EXPECT_FALSE(revs[0].complete);
  EXPECT_EQ(revs[0].points.size(), 5u * 24u * 16u);
  EXPECT_EQ(revs[1].points.size(), 7u * 24u * 16u);
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, AskingForReturnsTheRecordingDoesNotHaveFails) {
  const auto file = temp_path("mode.pcap");
  {
    UdpPcapWriter w(file);
    w.write(spin_time(0), spin_packet(0));  // strongest-return packet
  }
  Vlp16PcapOptions options;
  options.decoder.returns = ReturnSelection::kLast;
  const std::string msg = read_error(file, options);
  EXPECT_TRUE(contains(msg, "packet 1: recorded in return mode 0x37")) << msg;
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, CorruptBlockFlagIsMalformed) {
  const auto file = temp_path("flag.pcap");
  {
    UdpPcapWriter w(file);
    Vlp16Payload p = spin_packet(0);
    p[5 * vlp16::kBlockSize] = 0x00;
    w.write(spin_time(0), p);
    w.write(spin_time(1), spin_packet(1));
  }
  Vlp16PcapStats stats;
  read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.malformed, 1u);
  EXPECT_EQ(stats.data_packets, 1u);
  std::filesystem::remove(file);
}

TEST(VelodyneBadInput, NotAPcapFileIsRejected) {
  const auto file = temp_path("text.pcap");
  {
    std::ofstream out(file);
    out << "this is not a capture\n";
  }
  const std::string msg = read_error(file);
  EXPECT_TRUE(contains(msg, file.string())) << msg;
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace perennial::sensor
