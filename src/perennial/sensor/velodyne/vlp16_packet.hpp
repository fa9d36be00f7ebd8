#pragma once
// The VLP-16 data packet layout and firing timing (VLP-16 User Manual, rev. E, sections 9.3 and 9.5).
// Shared by the writer and the decoder so both agree on every byte.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace perennial::sensor {

/// Return mode byte (packet offset 1204).
enum class ReturnMode : std::uint8_t { kStrongest = 0x37, kLast = 0x38, kDual = 0x39 };

namespace vlp16 {

inline constexpr std::size_t kPacketSize = 1206;      ///< UDP payload of a data packet [bytes]
inline constexpr std::uint16_t kDataPort = 2368;      ///< default destination port of data packets
inline constexpr std::uint16_t kPositionPort = 8308;  ///< GPS/position packets (ignored here)
inline constexpr int kBlocks = 12;                    ///< data blocks per packet
inline constexpr std::size_t kBlockSize = 100;  ///< flag(2) + azimuth(2) + 32 x (distance 2 + intensity 1)
inline constexpr int kLasers = 16;
inline constexpr int kSequencesPerBlock = 2;  ///< a VLP-16 block holds two firing sequences
inline constexpr int kSequencesPerPacket = kBlocks * kSequencesPerBlock;
inline constexpr std::uint16_t kBlockFlag = 0xEEFF;    ///< bytes 0xFF 0xEE read little-endian
inline constexpr std::size_t kTimestampOffset = 1200;  ///< uint32 LE, microseconds past the top of the hour
inline constexpr std::size_t kReturnModeOffset = 1204;
inline constexpr std::size_t kFactoryOffset = 1205;
inline constexpr std::uint8_t kFactoryVlp16 = 0x22;  ///< product id of the VLP-16 (and the Puck LITE)
inline constexpr double kDistanceUnit_m = 0.002;     ///< 2 mm per distance count
inline constexpr double kFiringPeriod_s = 2.304e-6;  ///< between two lasers of one sequence
inline constexpr double kSequencePeriod_s =
    55.296e-6;                                ///< between two firing sequences (16 firings + recharge)
inline constexpr double kMaxRange_m = 130.0;  ///< beyond this the sensor reports no return

/// Factory default vertical angles [deg] per laser id: interleaved, -15 (id 0) ... +15 (id 15).
inline constexpr std::array<double, kLasers> kDefaultElevation_deg = {-15, 1, -13, 3,  -11, 5,  -9, 7,
                                                                      -7,  9, -5,  11, -3,  13, -1, 15};

/// The Velodyne sensor a product id (factory byte, offset 1205) names, "" for an id not listed: the VLP-16
/// manual's table of factory byte values (rev. E, 9.3.1.7), with 0xA1 for the VLS-128 as its later
/// firmware and the Velodyne drivers (ROS velodyne, VeloView, nebula) have it (the manual lists 0x63).
constexpr std::string_view model_name(std::uint8_t product_id) {
  switch (product_id) {
    case 0x21:
      return "HDL-32E";
    case 0x22:
      return "VLP-16";
    case 0x24:
      return "Puck Hi-Res";
    case 0x28:
      return "VLP-32C";
    case 0x31:
      return "Velarray";
    case 0x63:
    case 0xA1:
      return "VLS-128";
    default:
      return "";
  }
}

/// Byte helpers: packets are little-endian whatever the host.
inline std::uint16_t read_u16(const std::uint8_t* p) {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t read_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
inline void write_u16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v & 0xFF);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void write_u32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFF);
}

/// Offset of a firing's time from the start of its block [s]: sequence 0 or 1, laser 0..15.
inline constexpr double firing_offset_s(int sequence, int laser) {
  return sequence * kSequencePeriod_s + laser * kFiringPeriod_s;
}

}  // namespace vlp16
}  // namespace perennial::sensor
