// Vlp16PcapIndex: sweeps decoded again from their packets equal what a plain reading gives, through the
// odd packets a recording holds (position packets, wrong sizes, time going back, gaps).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_index.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_stream.hpp"

namespace perennial::sensor {
namespace {

constexpr double kT0 = 1700000000.0;

Vlp16Payload spin_packet(int k) {
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) {
    seq[s].azimuth_deg = std::fmod(0.199 * (24 * k + s), 360.0);
    for (int l = 0; l < 16; ++l)  // ranges that vary, some out of range (no return)
      seq[s].range_m[static_cast<std::size_t>(l)] =
          static_cast<float>((k * 7 + s * 3 + l * 5) % 23 == 0 ? 0.0 : 2.0 + 0.37 * ((k + s + l) % 40));
  }
  const auto us = static_cast<std::uint32_t>(
      std::llround(std::fmod(kT0 + k * 24 * vlp16::kSequencePeriod_s, 3600.0) * 1e6));
  return encode_vlp16_packet(seq, us);
}
double spin_time(int k) { return kT0 + k * 24 * vlp16::kSequencePeriod_s; }

void expect_same(const LidarRevolution& a, const LidarRevolution& b, std::size_t k) {
  EXPECT_EQ(a.index, b.index) << k;
  EXPECT_EQ(a.start_time, b.start_time) << k;
  EXPECT_EQ(a.end_time, b.end_time) << k;
  EXPECT_EQ(a.complete, b.complete) << k;
  EXPECT_EQ(a.returns, b.returns) << k;
  EXPECT_EQ(a.first_return_time, b.first_return_time) << k;
  EXPECT_EQ(a.last_return_time, b.last_return_time) << k;
  ASSERT_EQ(a.points.size(), b.points.size()) << k;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    const LidarPoint &p = a.points[i], &q = b.points[i];
    ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.time == q.time && p.azimuth == q.azimuth &&
                p.laser_id == q.laser_id && p.intensity == q.intensity)
        << k << " " << i;
  }
}

TEST(Vlp16PcapIndex, SweepsDecodedAgainEqualAPlainReadingThroughOddPackets) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_index.pcap");
  for (const PcapLinkType link : {PcapLinkType::kEthernet, PcapLinkType::kLinuxCooked}) {
    {
      UdpPcapWriter w(file, link);
      for (int k = 0; k < 400; ++k) {
        if (k >= 150 && k < 160) continue;  // lost packets: a gap cuts the sweep there
        w.write(spin_time(k), spin_packet(k));
        if (k % 50 == 7) {  // a position packet and a short datagram in between
          UdpEndpoints position;
          position.src_port = position.dst_port = vlp16::kPositionPort;
          w.write(spin_time(k) + 1e-5, std::vector<std::uint8_t>(512, 0), position);
          w.write(spin_time(k) + 2e-5, std::vector<std::uint8_t>(1000, 0));
        }
        if (k == 220) w.write(spin_time(k) + 3e-5, spin_packet(k - 1));  // time goes back: skipped
      }
    }
    Vlp16PcapStats plain_stats;
    const std::vector<LidarRevolution> plain = read_vlp16_pcap(file, {}, &plain_stats);
    const Vlp16PcapIndex index(file);
    EXPECT_TRUE(index.on_demand());
    ASSERT_EQ(index.size(), plain.size());
    ASSERT_GE(plain.size(), 6u);
    EXPECT_EQ(index.stats().data_packets, plain_stats.data_packets);
    EXPECT_EQ(index.stats().returns, plain_stats.returns);
    EXPECT_EQ(index.stats().gaps, 1u);
    EXPECT_EQ(index.stats().time_backwards, 1u);
    EXPECT_EQ(index.stats().other_port, plain_stats.other_port);
    EXPECT_EQ(index.stats().wrong_size, plain_stats.wrong_size);
    EXPECT_EQ(index.stats().points, 0u);
    for (std::size_t k = plain.size(); k-- > 0;) {  // any order
      EXPECT_TRUE(index.sweep(k).points.empty());
      expect_same(index.revolution(k), plain[k], k);
    }
  }
  std::filesystem::remove(file);
}

TEST(Vlp16PcapIndex, AFileChangedAfterIndexingIsAClearError) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_changed.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 200; ++k) w.write(spin_time(k), spin_packet(k));
  }
  const Vlp16PcapIndex index(file);
  ASSERT_GE(index.size(), 2u);
  {
    UdpPcapWriter w(file);  // another recording of the same length, other times
    for (int k = 0; k < 200; ++k) w.write(spin_time(k + 5000), spin_packet(k + 5000));
  }
  try {
    (void)index.revolution(1);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string() + ": packet "), std::string::npos) << e.what();
  }
  std::filesystem::remove(file);
}

// The same sweeps read as a stream (a drive too long to index up front): what a plain reading gives, with
// only the sweep at hand's packets remembered.
TEST(Vlp16PcapStream, SweepsEqualAPlainReadingHoldingASweepsPackets) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_stream.pcap");
  {
    UdpPcapWriter w(file);
    for (int k = 0; k < 3000; ++k) {
      if (k >= 1500 && k < 1510) continue;  // a gap
      w.write(spin_time(k), spin_packet(k));
      if (k == 2200) w.write(spin_time(k) + 3e-5, spin_packet(k - 1));  // time goes back: skipped
    }
  }
  Vlp16PcapStats plain_stats;
  const std::vector<LidarRevolution> plain = read_vlp16_pcap(file, {}, &plain_stats);
  ASSERT_GE(plain.size(), 30u);
  Vlp16PcapStream stream(file);
  EXPECT_TRUE(stream.on_demand());
  std::size_t k = 0, most = 0;
  while (const auto sweep = stream.next()) {
    ASSERT_LT(k, plain.size());
    EXPECT_TRUE(sweep->points.empty());
    if (k % 2 == 0) expect_same(stream.points(), plain[k], k);  // decoded or not, in any pattern
    most = std::max(most, stream.packets_held());
    ++k;
  }
  EXPECT_EQ(k, plain.size());
  EXPECT_EQ(stream.stats().data_packets, plain_stats.data_packets);
  EXPECT_EQ(stream.stats().returns, plain_stats.returns);
  EXPECT_EQ(stream.stats().gaps, 1u);
  EXPECT_EQ(stream.stats().time_backwards, 1u);
  EXPECT_LE(most, 200u);  // a turn is ~75 packets; the whole file is 3000
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace perennial::sensor
