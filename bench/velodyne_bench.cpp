// VLP-16 front end throughput: packet decoding (packets/s, points/s), whole-pcap reading, and the
// occupancy vector of one revolution. The sensor makes 754 packets/s (single return) or 1508 (dual).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_writer.hpp"

namespace {

using namespace perennial::sensor;

// A full packet: every laser returns (the worst case for the decoder).
Vlp16Payload full_packet(ReturnMode mode) {
  std::array<FiringSequence, 24> seq{};
  for (int s = 0; s < 24; ++s) {
    seq[s].azimuth_deg = mode == ReturnMode::kDual ? 0.4 * (s / 4) : 0.2 * s;
    for (int l = 0; l < 16; ++l)
      seq[s].range_m[l] = 5.0f + 0.37f * static_cast<float>(l + (s % 4 == 2 ? 3 : 0));
  }
  return encode_vlp16_packet(seq, 123456, mode);
}

void decode(benchmark::State& state, ReturnMode mode) {
  const Vlp16Payload packet = full_packet(mode);
  const Vlp16Decoder decoder;
  std::vector<LidarPoint> points;
  std::vector<SequenceStart> sequences;
  points.reserve(800);
  std::size_t total = 0;
  for (auto _ : state) {
    points.clear();
    sequences.clear();
    decoder.decode(packet, 1700000000.0, points, &sequences);
    benchmark::DoNotOptimize(points.data());
    total += points.size();
  }
  state.counters["packets/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}
void BM_DecodePacketStrongest(benchmark::State& state) { decode(state, ReturnMode::kStrongest); }
void BM_DecodePacketDual(benchmark::State& state) { decode(state, ReturnMode::kDual); }
BENCHMARK(BM_DecodePacketStrongest);
BENCHMARK(BM_DecodePacketDual);

// The mount of the simulated car (1.85 m high), for the occupancy vector's band windows.
Eigen::Isometry3d car_mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.5, 0.0, 1.85);
  return T;
}

// The same full packet with the decoder's laser windows of the occupancy vector's band (0.5..1.7 m,
// 1..40 m): only the returns that can land in the band become points (here the downward lasers at 5..11 m).
void BM_DecodePacketBandWindows(benchmark::State& state) {
  const Vlp16Payload packet = full_packet(ReturnMode::kStrongest);
  Vlp16DecoderOptions options;
  OccupancyVectorOptions band;
  band.max_range_m = 40.0;
  options.laser_windows = band_range_windows(options.calibration, band, car_mount());
  const Vlp16Decoder decoder(options);
  std::vector<LidarPoint> points;
  std::vector<SequenceStart> sequences;
  points.reserve(800);
  std::size_t total = 0;
  for (auto _ : state) {
    points.clear();
    sequences.clear();
    decoder.decode(packet, 1700000000.0, points, &sequences);
    benchmark::DoNotOptimize(points.data());
    total += points.size();
  }
  state.counters["packets/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(total), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_DecodePacketBandWindows);

// Reading a pcap end to end (libpcap, checks, decoding, revolutions): 1 s of data, 754 packets.
void BM_ReadPcap(benchmark::State& state) {
  const auto file =
      std::filesystem::temp_directory_path() / ("perennial_bench_" + std::to_string(::getpid()) + ".pcap");
  {
    Vlp16PcapWriter writer(file);
    std::array<float, 16> r{};
    r.fill(9.0f);
    const std::array<std::uint8_t, 16> in{};
    const double step = 360.0 * 10.0 * vlp16::kSequencePeriod_s;
    for (int s = 0; s < 754 * 24; ++s)
      writer.add_firing_sequence(1700000000.0 + s * vlp16::kSequencePeriod_s, std::fmod(step * s, 360.0), r,
                                 in);
  }
  std::size_t packets = 0, points = 0;
  for (auto _ : state) {
    Vlp16PcapReader reader(file);
    while (auto rev = reader.next()) benchmark::DoNotOptimize(rev->points.data());
    packets += reader.stats().data_packets;
    points += reader.stats().points;
  }
  std::filesystem::remove(file);
  state.counters["packets/s"] = benchmark::Counter(static_cast<double>(packets), benchmark::Counter::kIsRate);
  state.counters["points/s"] = benchmark::Counter(static_cast<double>(points), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReadPcap)->Unit(benchmark::kMillisecond);

// One revolution (28.9k points) to an occupancy vector with per-point motion compensation.
void BM_OccupancyVector(benchmark::State& state) {
  LidarRevolution rev;
  for (int s = 0; s < 1808; ++s)
    for (int l = 0; l < 16; ++l) {
      const double az = 2 * M_PI * s / 1808, el = vlp16::kDefaultElevation_deg[l] * M_PI / 180, d = 15.0;
      LidarPoint p;
      p.x = static_cast<float>(d * std::cos(el) * std::cos(az));
      p.y = static_cast<float>(-d * std::cos(el) * std::sin(az));
      p.z = static_cast<float>(d * std::sin(el));
      p.distance = static_cast<float>(d);
      p.time = s * vlp16::kSequencePeriod_s + l * vlp16::kFiringPeriod_s;
      rev.points.push_back(p);
    }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation().z() = 1.8;
  const OccupancyVectorBuilder builder({}, T);
  const auto pose = [](double t) { return perennial::Pose2{5.0 * t, 0.0, 0.2 * t}; };
  for (auto _ : state) benchmark::DoNotOptimize(builder.build(rev, pose).points.data());
  state.counters["points/s"] =
      benchmark::Counter(static_cast<double>(rev.points.size()) * static_cast<double>(state.iterations()),
                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_OccupancyVector)->Unit(benchmark::kMicrosecond);

}  // namespace
