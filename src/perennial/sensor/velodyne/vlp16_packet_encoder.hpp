#pragma once
// Builds the 1206-byte payload of a VLP-16 single-return data packet from firing sequences.
#include <array>
#include <cstdint>
#include <span>

#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {

struct FiringSequence {
  double azimuth_deg = 0.0;                 ///< of the sequence's first firing, [0, 360)
  std::array<float, 16> range_m{};          ///< per laser id; 0 or > 130 m = no return
  std::array<std::uint8_t, 16> intensity{};
};

using Vlp16Payload = std::array<std::uint8_t, vlp16::kPacketSize>;

/// Encodes up to 24 sequences (two per block; the block keeps the first one's azimuth). Missing sequences
/// become "no return" and missing blocks get an azimuth extrapolated from the last step, so a partial
/// packet still decodes sensibly.
Vlp16Payload encode_vlp16_packet(std::span<const FiringSequence> sequences, std::uint32_t us_past_hour,
                                 ReturnMode mode = ReturnMode::kStrongest);

}  // namespace perennial::sensor
