#include "perennial/sensor/velodyne/vlp16_packet_encoder.hpp"

#include <algorithm>
#include <cmath>

namespace perennial::sensor {
namespace {

// One block at 600 rpm spans 2 x 55.296 us x 3600 deg/s; used only when a packet has a single block.
constexpr double kDefaultBlockStep_deg = 2 * vlp16::kSequencePeriod_s * 3600.0;

std::uint16_t encode_azimuth(double deg) {
  long centi = std::lround(deg * 100.0) % 36000;
  if (centi < 0) centi += 36000;
  return static_cast<std::uint16_t>(centi);
}

std::uint16_t encode_distance(float range_m) {
  if (!(range_m > 0.0f) || range_m > vlp16::kMaxRange_m) return 0;
  return static_cast<std::uint16_t>(std::lround(range_m / vlp16::kDistanceUnit_m));
}

}  // namespace

Vlp16Payload encode_vlp16_packet(std::span<const FiringSequence> sequences, std::uint32_t us_past_hour,
                                 ReturnMode mode) {
  Vlp16Payload out{};
  const std::size_t n = std::min<std::size_t>(sequences.size(), vlp16::kSequencesPerPacket);
  const std::size_t used_blocks = (n + 1) / 2;
  double step_deg = kDefaultBlockStep_deg;
  if (used_blocks >= 2) {
    const double a = sequences[2 * (used_blocks - 2)].azimuth_deg;
    const double b = sequences[2 * (used_blocks - 1)].azimuth_deg;
    step_deg = std::remainder(b - a, 360.0);
  }
  for (std::size_t block = 0; block < vlp16::kBlocks; ++block) {
    std::uint8_t* p = out.data() + block * vlp16::kBlockSize;
    vlp16::write_u16(p, vlp16::kBlockFlag);
    double azimuth = 0.0;
    if (block < used_blocks) {
      azimuth = sequences[2 * block].azimuth_deg;
    } else if (used_blocks > 0) {
      azimuth = sequences[2 * (used_blocks - 1)].azimuth_deg + step_deg * static_cast<double>(block - used_blocks + 1);
    }
    vlp16::write_u16(p + 2, encode_azimuth(azimuth));
    for (std::size_t seq = 0; seq < 2; ++seq) {
      const std::size_t index = 2 * block + seq;
      for (std::size_t laser = 0; laser < vlp16::kLasers; ++laser) {
        std::uint8_t* c = p + 4 + 3 * (seq * vlp16::kLasers + laser);
        if (index < n) {
          vlp16::write_u16(c, encode_distance(sequences[index].range_m[laser]));
          c[2] = sequences[index].intensity[laser];
        }
      }
    }
  }
  vlp16::write_u32(out.data() + vlp16::kTimestampOffset, us_past_hour);
  out[vlp16::kReturnModeOffset] = static_cast<std::uint8_t>(mode);
  out[vlp16::kFactoryOffset] = vlp16::kFactoryVlp16;
  return out;
}

}  // namespace perennial::sensor
