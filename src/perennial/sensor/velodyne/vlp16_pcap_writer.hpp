#pragma once
// Writes synthetic VLP-16 data packets into a pcap file, so simulated drives look like real recordings
// and go through the same decoder (and open in tcpdump/Wireshark).
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {

/// Writes VLP-16 data packets (1206-byte UDP payloads, port 2368) into a pcap file readable by tcpdump/Wireshark.
/// Strongest-return mode; Ethernet + IPv4 + UDP from 192.168.1.201:2368 to 255.255.255.255:2368.
class Vlp16PcapWriter {
 public:
  explicit Vlp16PcapWriter(const std::filesystem::path& file);  // throws perennial::InputError naming the file on failure
  ~Vlp16PcapWriter();  // closes (flushes a partial packet)
  Vlp16PcapWriter(const Vlp16PcapWriter&) = delete;
  Vlp16PcapWriter& operator=(const Vlp16PcapWriter&) = delete;

  /// One firing sequence: the 16 lasers fired once (laser index 0..15 = the VLP-16 channel/laser id, whose
  /// elevations are -15,1,-13,3,-11,5,-9,7,-7,9,-5,11,-3,13,-1,15 deg). stamp_s is absolute UNIX time of the
  /// sequence's first firing; azimuth_deg in [0,360). range_m 0 (or beyond 130 m) = no return; intensity 0..255.
  /// Firing sequences come every 55.296 us; 24 sequences make one packet (12 blocks x 2), the packet stamped
  /// with the time of its first sequence (us past the top of the hour) and the pcap record time.
  /// Only the azimuth of each block's first sequence is stored (as the sensor does); the decoder
  /// interpolates the second one.
  void add_firing_sequence(double stamp_s, double azimuth_deg, const std::array<float, 16>& range_m,
                           const std::array<std::uint8_t, 16>& intensity);
  /// Flushes a partial packet (missing sequences are written as "no return") and closes the file. Idempotent.
  void close();
  [[nodiscard]] std::size_t packets_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace perennial::sensor
