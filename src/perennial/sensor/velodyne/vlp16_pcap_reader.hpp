#pragma once
// Reads a VLP-16 recording (pcap) sweep by sweep: UDP datagrams -> checked data packets -> points with
// absolute time -> revolutions. Odd packets are skipped and counted (or rejected in strict mode).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/pcap_udp_reader.hpp"
#include "perennial/sensor/velodyne/revolution_assembler.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_stream.hpp"

namespace perennial::sensor {

/// A decoded data packet: where to read it again and the absolute time the reader gave it.
struct Vlp16PacketRef {
  std::uint64_t payload_offset = UdpDatagram::kNoOffset;  ///< in the file (classic pcap only)
  std::size_t record = 0;                                 ///< 1-based pcap record number
  double time = 0.0;                                      ///< of the packet's first firing [s]
  std::uint32_t us_past_hour = 0;                         ///< the packet's own timestamp
};

class Vlp16PcapReader {
 public:
  /// Throws perennial::InputError naming the file when it cannot be opened.
  Vlp16PcapReader(const std::filesystem::path& file, const Vlp16PcapOptions& options = {});

  /// The next revolution (complete or not), std::nullopt at the end. Throws perennial::InputError with file
  /// and packet number on a cut record, a return-mode mismatch, or (strict) any skipped packet; and, at the
  /// end, naming the file and what it holds instead, when it held no VLP-16 data packet at all (e.g. the
  /// packets of another Velodyne model, see no_vlp16_data_message()).
  std::optional<LidarRevolution> next();
  [[nodiscard]] const Vlp16PcapStats& stats() const;
  /// The decoded data packets so far, in order (LidarRevolution::packets indexes them); empty unless
  /// Vlp16PcapOptions::record_packets.
  [[nodiscard]] const std::vector<Vlp16PacketRef>& packets() const { return packets_; }
  /// The same, moved out (the reader keeps none).
  [[nodiscard]] std::vector<Vlp16PacketRef> take_packets() { return std::move(packets_); }
  /// Forgets the packets before number `first` (a streaming user is done with them): packets() then
  /// starts at packet packets_first().
  void forget_packets_before(std::size_t first);
  [[nodiscard]] std::size_t packets_first() const { return packets_first_; }

 private:
  bool read_packet();  // false at end of file

  std::filesystem::path file_;
  Vlp16PcapOptions options_;
  PcapUdpReader udp_;
  Vlp16PacketStream stream_;
  mutable Vlp16PcapStats stats_;  // composed by stats()
  std::size_t other_port_ = 0;
  std::size_t revolutions_ = 0;
  std::vector<LidarRevolution> ready_;
  std::vector<Vlp16PacketRef> packets_;
  std::size_t packets_first_ = 0;  // the number of packets_[0]
  std::size_t ready_next_ = 0;
  bool finished_ = false;
};

/// Why a recording that gave no VLP-16 data packet is unusable, in one line naming the file: "<file>: 1200
/// data packets of a Velodyne HDL-32E (factory byte 0x21): perennial decodes VLP-16 packets only", or the
/// datagrams on the data port that were not VLP-16 data, or that there were none.
std::string no_vlp16_data_message(const std::filesystem::path& file, const Vlp16PcapStats& stats,
                                  std::uint16_t data_port);

/// Reads a whole recording into memory (small files, tests); `stats` receives the counters when given.
std::vector<LidarRevolution> read_vlp16_pcap(const std::filesystem::path& file,
                                             const Vlp16PcapOptions& options = {},
                                             Vlp16PcapStats* stats = nullptr);

}  // namespace perennial::sensor
