#pragma once
// A VLP-16 recording read front to back, a sweep at a time, each sweep's points decoded only when asked
// for, from its packets read again by offset: what Vlp16PcapIndex gives, in memory bounded by a sweep
// instead of the recording (only the packets of the sweep at hand are remembered). A file whose packets
// cannot be found again (pcapng, records cut to the snap length: checked on the first sweep) is decoded
// by a second reader kept in step, one sweep with points ahead of nothing.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_file.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {

class Vlp16PcapStream {
 public:
  /// The checks, counters, warnings and errors of Vlp16PcapReader (they come as the file is read).
  explicit Vlp16PcapStream(const std::filesystem::path& file, const Vlp16PcapOptions& options = {});

  /// The next sweep without its points (as Vlp16PcapIndex::sweep), std::nullopt at the end.
  std::optional<LidarRevolution> next();
  /// The sweep next() last gave, with its points (as Vlp16PcapIndex::revolution; InputError naming the
  /// file and packet when the file changed).
  [[nodiscard]] LidarRevolution points() const;
  /// Counters so far (`points` 0 when decoding on demand, as the index's).
  [[nodiscard]] const Vlp16PcapStats& stats() const;
  [[nodiscard]] bool on_demand() const { return full_ == nullptr; }
  /// Packet references held now: the current sweep's and those read past it (a regression check).
  [[nodiscard]] std::size_t packets_held() const { return reader_.packets().size(); }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  Vlp16PcapOptions options_;
  Vlp16PcapReader reader_;  // no points, the packets' references
  Vlp16PacketFile packets_;
  std::unique_ptr<Vlp16PcapReader> full_;  // not on demand: every sweep with points
  std::optional<LidarRevolution> sweep_;   // the current sweep (with points when full_)
  bool first_ = true;
  mutable Vlp16PcapStats stats_;
};

}  // namespace perennial::sensor
