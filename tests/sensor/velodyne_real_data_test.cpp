// Validation against real VLP-16 packets and the cloud an independent decoder (tier4/nebula) made from
// the last scan of the same recording (/work/shared/data/velodyne, see its README).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <vector>

#include "perennial/sensor/velodyne/pcap_udp_reader.hpp"
#include "perennial/sensor/velodyne/pcd_io.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {
namespace {

const std::filesystem::path kDir = std::filesystem::path(PERENNIAL_SHARED_DATA_DIR) / "velodyne";

// nebula's "time_stamp" of a point is its firing offset inside its packet from the single-return timing
// table: ((2 * block + sequence) * 55.296 + laser * 2.304) us. In units of 2.304 us that is
// (2 * block + sequence) * 24 + laser: an exact key of the firing within a packet.
int firing_key(int block, int sequence, int laser) { return (2 * block + sequence) * 24 + laser; }

struct KeyedPoint {
  LidarPoint point;
  int key;
};

// Decodes the packets of the revolution's time span one by one, to know each point's block, sequence and
// laser (nebula keeps a dual-return point seen twice in the even, last-return block).
std::vector<KeyedPoint> keyed_points(const std::filesystem::path& pcap, const Vlp16PcapOptions& options,
                                     const LidarRevolution& rev) {
  PcapUdpReader udp(pcap);
  const Vlp16Decoder decoder(options.decoder);
  std::vector<KeyedPoint> out;
  std::vector<LidarPoint> points;
  while (auto d = udp.next()) {
    const double t0 = vlp16_packet_time(Vlp16Decoder::packet_us_past_hour(d->payload), d->record_time_s);
    points.clear();
    decoder.decode(d->payload, t0, points);
    for (const LidarPoint& p : points) {
      if (p.time < rev.start_time || p.time > rev.end_time + 60e-6) continue;
      const auto slot = static_cast<int>(std::lround((p.time - t0) / vlp16::kFiringPeriod_s));  // pair*48 + seq*24 + laser
      const int pair = slot / 48, sequence = (slot / 24) % 2, laser = slot % 24;
      EXPECT_EQ(laser, p.laser_id);
      const int block = 2 * pair + (p.return_type == ReturnType::kStrongest ? 1 : 0);
      out.push_back({p, firing_key(block, sequence, laser)});
    }
  }
  return out;
}

struct Comparison {
  std::size_t matched = 0;
  double max_distance_error = 0.0, max_azimuth_error = 0.0, max_elevation_error = 0.0;
  std::size_t channel_mismatches = 0, intensity_mismatches = 0;
};

double angle_gap(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * std::numbers::pi)); }

// Each reference point pairs with the unused decoded point of the same firing key whose azimuth is nearest:
// the same key recurs once per packet, 2.4 deg apart, far more than any azimuth difference.
Comparison compare(const PcdCloud& ref, const std::vector<KeyedPoint>& mine) {
  std::map<int, std::vector<std::size_t>> by_key;
  for (std::size_t i = 0; i < mine.size(); ++i) by_key[mine[i].key].push_back(i);
  std::vector<bool> used(mine.size(), false);
  const auto& channel = ref.field("channel");
  const auto& azimuth = ref.field("azimuth");
  const auto& distance = ref.field("distance");
  const auto& elevation = ref.field("elevation");
  const auto& stamp = ref.field("time_stamp");
  const auto& intensity = ref.field("intensity");
  Comparison c;
  for (std::size_t r = 0; r < ref.size(); ++r) {
    const int key = static_cast<int>(std::lround(stamp[r] / (vlp16::kFiringPeriod_s * 1e9)));
    std::size_t best = mine.size();
    for (std::size_t i : by_key[key])
      if (!used[i] && (best == mine.size() || angle_gap(mine[i].point.azimuth, azimuth[r]) <
                                                  angle_gap(mine[best].point.azimuth, azimuth[r])))
        best = i;
    if (best == mine.size()) continue;
    used[best] = true;
    const LidarPoint& p = mine[best].point;
    ++c.matched;
    c.max_distance_error = std::max(c.max_distance_error, std::abs(p.distance - distance[r]));
    c.max_azimuth_error = std::max(c.max_azimuth_error, angle_gap(p.azimuth, azimuth[r]));
    // nebula stores sin(elevation) in its "elevation" field.
    c.max_elevation_error = std::max(c.max_elevation_error, std::abs(p.elevation - std::asin(elevation[r])));
    c.channel_mismatches += p.ring != static_cast<int>(channel[r]);
    c.intensity_mismatches += p.intensity != static_cast<int>(intensity[r]);
  }
  return c;
}

class VelodyneRealData : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* name : {"vlp16_nebula_4scans.pcap", "vlp16_1673400472138016708.pcd", "VLP16_calibration.yaml"})
      if (!std::filesystem::exists(kDir / name)) GTEST_SKIP() << "real VLP-16 data missing: " << (kDir / name);
  }
};

TEST_F(VelodyneRealData, ReadsAllPacketsOfTheRecording) {
  Vlp16PcapStats stats;
  const auto revolutions = read_vlp16_pcap(kDir / "vlp16_nebula_4scans.pcap", {}, &stats);
  EXPECT_EQ(stats.records, 603u);
  EXPECT_EQ(stats.data_packets, 603u);
  EXPECT_EQ(stats.skipped(), 0u);
  EXPECT_EQ(stats.gaps, 0u);
  // Azimuth wraps at packets 151, 302, 453 and 603: three whole sweeps between a partial first and last.
  ASSERT_EQ(revolutions.size(), 5u);
  EXPECT_FALSE(revolutions.front().complete);
  EXPECT_FALSE(revolutions.back().complete);
  for (std::size_t i = 1; i + 1 < revolutions.size(); ++i) {
    EXPECT_TRUE(revolutions[i].complete) << i;
    EXPECT_NEAR(revolutions[i].end_time - revolutions[i].start_time, 0.1, 0.002) << "10 Hz sweeps";
  }
}

// The reference decoder's settings: the calibration file, 0.3 m minimum range, dual return, and (nebula's
// cloud_max_angle) no firing past 359 deg.
Vlp16PcapOptions reference_options() {
  Vlp16PcapOptions options;
  options.decoder.calibration = Vlp16Calibration::load_yaml(kDir / "VLP16_calibration.yaml");
  options.decoder.min_range_m = 0.3;
  options.decoder.returns = ReturnSelection::kDual;
  options.decoder.azimuth_max_deg = 359.0;
  return options;
}

TEST_F(VelodyneRealData, MatchesTheNebulaReferenceCloud) {
  const Vlp16PcapOptions options = reference_options();
  const auto revolutions = read_vlp16_pcap(kDir / "vlp16_nebula_4scans.pcap", options);
  const PcdCloud ref = read_pcd(kDir / "vlp16_1673400472138016708.pcd");
  ASSERT_EQ(ref.size(), 14831u);
  ASSERT_EQ(revolutions.size(), 5u);
  const LidarRevolution& rev = revolutions[3];  // the last whole sweep
  ASSERT_TRUE(rev.complete);

  // Point count: we cut sweeps between firing sequences, nebula between blocks and it drops whole blocks
  // whose azimuth is past 359 deg. The last block before the wrap (359.9 deg) has its second sequence past
  // 0 deg: we keep it in this sweep, nebula drops it. Indoors only the 8 upper lasers return there.
  ASSERT_EQ(rev.points.size(), ref.size() + 8);
  std::size_t first_sequence = 0;
  while (first_sequence < rev.points.size() && rev.points[first_sequence].time - rev.start_time < 50e-6) ++first_sequence;
  EXPECT_EQ(first_sequence, 8u);
  for (std::size_t i = 0; i < first_sequence; ++i) EXPECT_LT(rev.points[i].azimuth, 0.25 * std::numbers::pi / 180);

  const Comparison c = compare(ref, keyed_points(kDir / "vlp16_nebula_4scans.pcap", options, rev));
  EXPECT_EQ(c.matched, ref.size());
  EXPECT_EQ(c.channel_mismatches, 0u);
  EXPECT_EQ(c.intensity_mismatches, 0u);
  EXPECT_LT(c.max_distance_error, 0.001);
  EXPECT_LT(c.max_elevation_error, 0.01);
  // Azimuth: we interpolate every firing (manual 9.6); nebula rounds to 0.01 deg, does not interpolate
  // the last block pair and gives dual "strongest" blocks the next pair's azimuth: up to 0.4 deg apart.
  EXPECT_LT(c.max_azimuth_error, 0.01);
  std::printf("[ reference ] matched %zu/%zu; max errors: distance %.1e m, azimuth %.1e rad, elevation %.1e rad\n",
              c.matched, ref.size(), c.max_distance_error, c.max_azimuth_error, c.max_elevation_error);
}

TEST_F(VelodyneRealData, FiringTimesFollowTheSpin) {
  // Per-point time and azimuth must tell the same story: a steady 10 Hz spin (azimuth linear in time).
  const auto revolutions = read_vlp16_pcap(kDir / "vlp16_nebula_4scans.pcap", reference_options());
  const LidarRevolution& rev = revolutions[2];
  // The last firings of a sweep pass 360 deg and wrap to 0: unwrap them.
  auto unwrapped = [&](const LidarPoint& p) { return p.time - rev.start_time > 0.05 && p.azimuth < 1.0 ? p.azimuth + 2 * std::numbers::pi : p.azimuth; };
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const auto n = static_cast<double>(rev.points.size());
  for (const LidarPoint& p : rev.points) {
    const double t = p.time - rev.start_time, a = unwrapped(p);
    sx += t, sy += a, sxx += t * t, sxy += t * a;
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double intercept = (sy - slope * sx) / n;
  double worst = 0.0;
  for (const LidarPoint& p : rev.points)
    worst = std::max(worst, std::abs(unwrapped(p) - (intercept + slope * (p.time - rev.start_time))));
  EXPECT_NEAR(slope, 2 * std::numbers::pi * 10.0, 2 * std::numbers::pi * 0.2);  // 600 rpm +- 2 %
  EXPECT_LT(worst, 0.005) << "rad off the fitted spin";
  // Within a firing sequence, lasers are 2.304 us apart (to the 0.24 us a double keeps of UNIX time).
  for (std::size_t i = 1; i < rev.points.size(); ++i) {
    const LidarPoint &a = rev.points[i - 1], &b = rev.points[i];
    if (b.laser_id > a.laser_id && b.time - a.time < 40e-6) {
      ASSERT_NEAR(b.time - a.time, (b.laser_id - a.laser_id) * 2.304e-6, 5e-7);
    }
  }
}

TEST_F(VelodyneRealData, RecorderTimeSourceAlignsAFreeRunningClock) {
  // This sensor was not GPS-synchronized: its "past the hour" clock is ~1531 s behind the recorder's.
  Vlp16PcapOptions options;
  const auto sensor = read_vlp16_pcap(kDir / "vlp16_nebula_4scans.pcap", options);
  options.time_source = TimeSource::kRecorder;
  const auto recorder = read_vlp16_pcap(kDir / "vlp16_nebula_4scans.pcap", options);
  ASSERT_EQ(sensor.size(), recorder.size());
  EXPECT_NEAR(recorder.front().start_time, 1673400471.737763, 1e-6);  // the first record's pcap time
  EXPECT_NEAR(recorder.front().start_time - sensor.front().start_time, 1673400471.737763 - 1673398940.554572, 1e-5);
  for (std::size_t i = 0; i < sensor.size(); ++i)  // same relative timing
    EXPECT_NEAR(recorder[i].end_time - recorder[i].start_time, sensor[i].end_time - sensor[i].start_time, 1e-9);
}

}  // namespace
}  // namespace perennial::sensor
