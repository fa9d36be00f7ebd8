#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"

namespace perennial::sensor {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::filesystem::path temp_path(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("perennial_" + std::to_string(::getpid()) + "_" + name);
}

// Range of laser l in sequence s: distinct per firing, within 1..40 m.
float range_of(int s, int l) { return 1.5f + 0.25f * static_cast<float>(l) + 0.001f * static_cast<float>(s % 997); }

// Writes `sequences` firing sequences at 10 Hz (0.199 deg per sequence) starting at azimuth start_deg.
void write_spin(const std::filesystem::path& file, int sequences, double t0, double start_deg) {
  Vlp16PcapWriter writer(file);
  const double step = 360.0 * 10.0 * vlp16::kSequencePeriod_s;
  for (int s = 0; s < sequences; ++s) {
    std::array<float, 16> r{};
    std::array<std::uint8_t, 16> in{};
    for (int l = 0; l < 16; ++l) r[l] = range_of(s, l), in[l] = static_cast<std::uint8_t>(l + s % 200);
    writer.add_firing_sequence(t0 + s * vlp16::kSequencePeriod_s, std::fmod(start_deg + step * s, 360.0), r, in);
  }
}

TEST(VelodyneDecoder, RoundTripsWriterOutputWithFiringTimesAndGeometry) {
  const auto file = temp_path("roundtrip.pcap");
  const double t0 = 1700000000.0 + 1234.5;
  write_spin(file, 24 * 20, t0, 10.0);  // 20 packets
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  ASSERT_EQ(revs.size(), 1u);
  EXPECT_EQ(stats.data_packets, 20u);
  const auto& pts = revs[0].points;
  ASSERT_EQ(pts.size(), 24u * 20u * 16u);
  const double step = 360.0 * 10.0 * vlp16::kSequencePeriod_s;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int s = static_cast<int>(i / 16), l = static_cast<int>(i % 16);
    const LidarPoint& p = pts[i];
    ASSERT_EQ(p.laser_id, l);
    EXPECT_NEAR(p.distance, range_of(s, l), 0.001 + 1e-6);  // 2 mm counts, rounded to nearest
    // The packet stamp has 1 us resolution.
    EXPECT_NEAR(p.time, t0 + s * vlp16::kSequencePeriod_s + l * vlp16::kFiringPeriod_s, 1e-6);
    // Azimuth: the written one plus the head's turn during the firing (interpolated, manual 9.6); only
    // block azimuths are stored (0.01 deg), so odd sequences are interpolated between blocks.
    const double expected = (10.0 + step * s + step * l * vlp16::kFiringPeriod_s / vlp16::kSequencePeriod_s) * kDeg;
    EXPECT_NEAR(p.azimuth, expected, 0.012 * kDeg) << "point " << i;
    EXPECT_NEAR(p.elevation, vlp16::kDefaultElevation_deg[l] * kDeg, 1e-6);
    EXPECT_EQ(p.ring, (l % 2 == 0) ? l / 2 : 8 + l / 2);
    EXPECT_EQ(p.intensity, l + s % 200);
    // x forward, y left, azimuth clockwise from x.
    const double c = p.distance * std::cos(p.elevation);
    EXPECT_NEAR(p.x, c * std::cos(p.azimuth), 1e-4);
    EXPECT_NEAR(p.y, -c * std::sin(p.azimuth), 1e-4);
    EXPECT_NEAR(p.z, p.distance * std::sin(p.elevation), 1e-4);
  }
  std::filesystem::remove(file);
}

TEST(VelodyneDecoder, FrameConventionXForwardYLeft) {
  // A return at azimuth 90 deg (clockwise from forward) lies on the right: -y.
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) seq[s].azimuth_deg = 90.0;  // a stopped head: no interpolation
  seq[0].range_m[1] = 10.0f;                                // laser 1: +1 deg
  const auto payload = encode_vlp16_packet(seq, 0);
  const Vlp16Decoder decoder;
  std::vector<LidarPoint> pts;
  decoder.decode(payload, 0.0, pts);
  ASSERT_EQ(pts.size(), 1u);
  EXPECT_NEAR(pts[0].x, 0.0, 1e-5);
  EXPECT_NEAR(pts[0].y, -10.0 * std::cos(1 * kDeg), 1e-5);
  EXPECT_NEAR(pts[0].z, 10.0 * std::sin(1 * kDeg), 1e-5);
}

TEST(VelodyneDecoder, CutsRevolutionsAtTheCutAngle) {
  const auto file = temp_path("cut.pcap");
  const int per_rev = 1808;  // 0.1 s / 55.296 us
  // From 350 deg: wraps past 0 deg after 50, 1859 and 3667 sequences, past 180 deg after 954, 2763, 4571.
  write_spin(file, per_rev * 3 + 10, 1700000000.0, 350.0);
  for (const double cut : {0.0, 180.0}) {
    Vlp16PcapOptions options;
    options.cut_angle_deg = cut;
    const auto revs = read_vlp16_pcap(file, options);
    ASSERT_EQ(revs.size(), 4u) << cut;
    EXPECT_FALSE(revs.front().complete);
    EXPECT_FALSE(revs.back().complete);
    for (std::size_t i = 1; i + 1 < revs.size(); ++i) {
      EXPECT_TRUE(revs[i].complete);
      EXPECT_EQ(revs[i].index, i);
      EXPECT_NEAR(static_cast<double>(revs[i].points.size()) / 16.0, per_rev, 2.0);
      // The first sequence starts just past the cut, the sweep's sequences just before it.
      const double first = std::remainder(revs[i].points.front().azimuth - cut * kDeg, 2 * std::numbers::pi);
      EXPECT_GE(first, 0.0);
      EXPECT_LT(first, 0.2 * kDeg);
      EXPECT_NEAR(revs[i].end_time - revs[i].start_time, 0.1, 1e-4);
    }
  }
  std::filesystem::remove(file);
}

// A dual-return packet: blocks (2g, 2g+1) = (last, strongest) with the same azimuth.
Vlp16Payload dual_packet() {
  std::array<FiringSequence, 24> seq{};
  for (int b = 0; b < 12; ++b)
    for (int k = 0; k < 2; ++k) seq[2 * b + k].azimuth_deg = 0.4 * (b / 2);
  // Pair 0, sequence 0: laser 0 has two returns (last 20 m, strongest 8 m); laser 1 one return seen by both.
  seq[0].range_m[0] = 20.0f, seq[0].intensity[0] = 10;  // block 0 = last
  seq[2].range_m[0] = 8.0f, seq[2].intensity[0] = 90;   // block 1 = strongest
  seq[0].range_m[1] = 5.0f, seq[2].range_m[1] = 5.0f;
  return encode_vlp16_packet(seq, 0, ReturnMode::kDual);
}

TEST(VelodyneDecoder, DualReturnEmitsBothReturnsOrOneWhenEqual) {
  const Vlp16Payload payload = dual_packet();
  Vlp16DecoderOptions options;
  options.returns = ReturnSelection::kDual;
  const Vlp16Decoder decoder(options);
  ASSERT_EQ(decoder.check(payload), PacketStatus::kOk);
  std::vector<LidarPoint> pts;
  decoder.decode(payload, 100.0, pts);
  ASSERT_EQ(pts.size(), 3u);
  EXPECT_FLOAT_EQ(pts[0].distance, 20.0f);
  EXPECT_EQ(pts[0].return_type, ReturnType::kLast);
  EXPECT_FLOAT_EQ(pts[1].distance, 8.0f);
  EXPECT_EQ(pts[1].return_type, ReturnType::kStrongest);
  EXPECT_EQ(pts[1].intensity, 90);
  EXPECT_DOUBLE_EQ(pts[0].time, pts[1].time);  // the same firing
  EXPECT_FLOAT_EQ(pts[2].distance, 5.0f);
  EXPECT_EQ(pts[2].return_type, ReturnType::kLastAndStrongest);
  EXPECT_NEAR(pts[2].time - pts[0].time, vlp16::kFiringPeriod_s, 1e-12);
  EXPECT_NEAR(Vlp16Decoder::packet_duration_s(ReturnMode::kDual), 12 * vlp16::kSequencePeriod_s, 1e-12);

  for (const auto& [selection, distance] : {std::pair{ReturnSelection::kLast, 20.0f}, std::pair{ReturnSelection::kStrongest, 8.0f}}) {
    options.returns = selection;
    const Vlp16Decoder one(options);
    pts.clear();
    one.decode(payload, 100.0, pts);
    ASSERT_EQ(pts.size(), 2u);
    EXPECT_FLOAT_EQ(pts[0].distance, distance);
    EXPECT_EQ(pts[1].return_type, ReturnType::kLastAndStrongest);
  }
}

TEST(VelodyneDecoder, ReturnSelectionMismatchIsReported) {
  std::array<FiringSequence, 1> seq{};
  const auto strongest = encode_vlp16_packet(seq, 0, ReturnMode::kStrongest);
  Vlp16DecoderOptions options;
  options.returns = ReturnSelection::kDual;
  EXPECT_EQ(Vlp16Decoder(options).check(strongest), PacketStatus::kReturnModeMismatch);
  options.returns = ReturnSelection::kLast;
  EXPECT_EQ(Vlp16Decoder(options).check(strongest), PacketStatus::kReturnModeMismatch);
  options.returns = ReturnSelection::kStrongest;
  EXPECT_EQ(Vlp16Decoder(options).check(strongest), PacketStatus::kOk);
}

TEST(VelodyneDecoder, RangeAndAzimuthWindowsDropPoints) {
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) seq[s].azimuth_deg = (s / 2) * 30.0;  // blocks at 0, 30, ..., 330 deg
  for (auto& s : seq) s.range_m.fill(0.2f), s.range_m[1] = 50.0f, s.range_m[2] = 129.0f;
  Vlp16DecoderOptions options;
  options.max_range_m = 100.0;
  std::vector<LidarPoint> pts;
  Vlp16Decoder(options).decode(encode_vlp16_packet(seq, 0), 0.0, pts);
  EXPECT_EQ(pts.size(), 24u);  // only the 50 m returns: 0.2 m < 0.3 m min, 129 m > 100 m max
  options.azimuth_min_deg = 300.0;  // wrap-around window: the front +-60 deg
  options.azimuth_max_deg = 60.0;
  pts.clear();
  Vlp16Decoder(options).decode(encode_vlp16_packet(seq, 0), 0.0, pts);
  for (const auto& p : pts) EXPECT_TRUE(p.azimuth <= 60.0 * kDeg || p.azimuth >= 300.0 * kDeg) << p.azimuth;
  // Laser 1 fires 2.304 us into each sequence, when a block at 60 deg has turned to 60.6: blocks
  // 0, 30, 300 and 330 give both sequences, 60 none.
  EXPECT_EQ(pts.size(), 4u * 2u);
}

TEST(VelodyneDecoder, PacketTimeTakesTheHourNearestTheRecordTime) {
  const double hour = 1700000000.0 - std::fmod(1700000000.0, 3600.0);
  EXPECT_DOUBLE_EQ(vlp16_packet_time(1'000'000, hour + 1.2), hour + 1.0);
  // Stamped at 59:59.9, recorded 0.2 s later in the next hour.
  EXPECT_NEAR(vlp16_packet_time(3'599'900'000u, hour + 3600.1), hour + 3599.9, 1e-6);
  // Sensor clock slightly ahead: stamped 00:00.05 of the next hour, recorded at 59:59.99.
  EXPECT_NEAR(vlp16_packet_time(50'000, hour + 3599.99), hour + 3600.05, 1e-6);
}

TEST(VelodyneDecoder, ReadsAcrossTheHourBoundary) {
  const auto file = temp_path("hour.pcap");
  const double hour = 1700002800.0;  // a multiple of 3600
  ASSERT_EQ(std::fmod(hour, 3600.0), 0.0);
  write_spin(file, 24 * 40, hour - 0.02, 0.0);  // 20 ms before to 33 ms after the hour
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.time_backwards, 0u);
  EXPECT_EQ(stats.gaps, 0u);
  ASSERT_EQ(revs.size(), 1u);
  EXPECT_NEAR(revs[0].start_time, hour - 0.02, 1e-6);
  EXPECT_NEAR(revs[0].end_time, hour - 0.02 + (24 * 40 - 1) * vlp16::kSequencePeriod_s, 1e-6);
  std::filesystem::remove(file);
}

TEST(VelodyneDecoder, ReadsLinuxCookedCaptures) {
  const auto file = temp_path("sll.pcap");
  {
    UdpPcapWriter writer(file, PcapLinkType::kLinuxCooked);
    std::array<FiringSequence, 24> seq{};
    for (int s = 0; s < 24; ++s) seq[s].azimuth_deg = 0.2 * s, seq[s].range_m.fill(7.0f);
    writer.write(1700000000.0, encode_vlp16_packet(seq, 0));
  }
  Vlp16PcapStats stats;
  const auto revs = read_vlp16_pcap(file, {}, &stats);
  EXPECT_EQ(stats.data_packets, 1u);
  ASSERT_EQ(revs.size(), 1u);
  EXPECT_EQ(revs[0].points.size(), 24u * 16u);
  std::filesystem::remove(file);
}

}  // namespace
}  // namespace perennial::sensor
