#pragma once
// A decoded LiDAR return and a revolution (one 360 deg sweep) of them, in the sensor frame.
// Sensor frame (ROS / Velodyne driver convention): x forward (away from the cable), y left, z up [m].
// Azimuth is the Velodyne one: 0 along +x, increasing clockwise seen from above, so
// x = d cos(el) cos(az), y = -d cos(el) sin(az), z = d sin(el) (without per-laser offsets).
#include <cstddef>
#include <cstdint>
#include <vector>

namespace perennial::sensor {

/// Which return a point is (bit mask: a dual-return point seen as both last and strongest has both bits).
enum class ReturnType : std::uint8_t { kStrongest = 1, kLast = 2, kLastAndStrongest = 3 };

struct LidarPoint {
  float x = 0.0f, y = 0.0f, z = 0.0f;  ///< sensor frame [m]
  float distance = 0.0f;               ///< corrected range [m]
  float azimuth = 0.0f;                ///< [rad] in [0, 2 pi), Velodyne convention (clockwise from +x)
  float elevation = 0.0f;              ///< [rad], positive up
  double time = 0.0;                   ///< absolute UNIX time of the firing [s]
  std::uint8_t intensity = 0;          ///< calibrated reflectivity 0..255
  std::uint8_t laser_id = 0;           ///< channel in firing order 0..15
  std::uint8_t ring = 0;               ///< beam index by elevation, 0 = lowest
  ReturnType return_type = ReturnType::kStrongest;
};

/// Where a sweep lies in the data packets it was assembled from (RevolutionAssembler::add calls, counted
/// from 0): from firing sequence first_sequence of packet first_packet up to, not including, sequence
/// end_sequence of packet end_packet (end_sequence 0: the sweep ends with packet end_packet - 1). Lets a
/// reader decode one sweep again from its packets alone (Vlp16PcapIndex).
struct PacketSpan {
  std::size_t first_packet = 0;
  std::uint32_t first_sequence = 0;
  std::size_t end_packet = 0;
  std::uint32_t end_sequence = 0;
};

struct LidarRevolution {
  std::size_t index = 0;           ///< 0-based count in the recording
  std::vector<LidarPoint> points;  ///< in firing order
  double start_time = 0.0;         ///< time of the first firing sequence [s]
  double end_time = 0.0;           ///< time of the last firing sequence [s]
  /// True when the sweep began and ended at the cut angle with no packet gap inside it (the first and
  /// last sweeps of a recording are usually partial).
  bool complete = false;
  /// Returns the decoder saw in the sweep, also those its laser windows kept from becoming points
  /// (Vlp16DecoderOptions::laser_windows), and the times of the earliest and the latest [s]. 0 for a
  /// revolution made by hand: then `points` alone describe the sweep.
  std::size_t returns = 0;
  double first_return_time = 0.0;
  double last_return_time = 0.0;
  PacketSpan packets;  ///< filled by RevolutionAssembler; zero for a revolution made by hand
};

}  // namespace perennial::sensor
