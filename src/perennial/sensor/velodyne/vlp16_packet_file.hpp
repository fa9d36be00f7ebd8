#pragma once
// The data packets of a classic pcap read again by their offsets (Vlp16PacketRef), and a sweep's points
// decoded from them: what the on-demand readers share (Vlp16PcapIndex holds every packet's reference,
// Vlp16PcapStream those of the sweep at hand).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {

class Vlp16PacketFile {
 public:
  /// Opens `file` for reading by offset; is_open() false when it cannot be.
  Vlp16PacketFile(const std::filesystem::path& file, const Vlp16DecoderOptions& decoder);
  ~Vlp16PacketFile();
  Vlp16PacketFile(const Vlp16PacketFile&) = delete;
  Vlp16PacketFile& operator=(const Vlp16PacketFile&) = delete;

  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  void close();
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

  /// Reads `packets` (consecutive in the file) in one pread into `buffer`; false when the file is shorter
  /// now. Safe from several threads at once.
  bool read(std::span<const Vlp16PacketRef> packets, std::vector<std::uint8_t>& buffer) const;
  /// Packet i of `packets` in a buffer read() filled from packets[0].
  [[nodiscard]] static std::span<const std::uint8_t> payload_in(const std::vector<std::uint8_t>& buffer,
                                                                std::span<const Vlp16PacketRef> packets,
                                                                std::size_t i);
  /// The payload passes the decoder's checks and carries the packet's own timestamp.
  [[nodiscard]] bool same_packet(std::span<const std::uint8_t> payload, const Vlp16PacketRef& packet) const;
  /// Whether every packet of `packets` is found again where it was read (a pcap cut to the snap length,
  /// or a pcapng, is not).
  [[nodiscard]] bool holds(std::span<const Vlp16PacketRef> packets) const;

  /// `sweep` (without points) with its points, as Vlp16PcapReader::next() makes them. `packets` holds the
  /// recording's packets from number `first` on (at least the sweep's). Throws perennial::InputError naming
  /// the file and packet when the file no longer holds the packet read before.
  [[nodiscard]] LidarRevolution decode(LidarRevolution sweep, std::span<const Vlp16PacketRef> packets,
                                       std::size_t first) const;

 private:
  std::filesystem::path file_;
  Vlp16Decoder decoder_;
  int fd_ = -1;
};

}  // namespace perennial::sensor
