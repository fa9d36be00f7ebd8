#pragma once
// A VLP-16 recording read once for what a drive needs up front -- every sweep's timing and return count,
// and where its packets are in the file -- with each sweep's points decoded only when asked for, from its
// packets read again by offset. A localization drive matches about one revolution in three (after 1 m
// driven or 0.5 s), so most revolutions are never decoded into points.
#include <cstddef>
#include <filesystem>
#include <span>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_packet_file.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {

class Vlp16PcapIndex {
 public:
  /// Reads the whole recording as Vlp16PcapReader does (the same checks, counters, warnings and errors;
  /// options.make_points and record_packets are set here), keeping the sweeps without their points.
  /// A file whose records cannot be found again (pcapng, or records libpcap cut to the snap length) is
  /// read a second time with points, and those are kept instead (on_demand() is then false).
  explicit Vlp16PcapIndex(const std::filesystem::path& file, const Vlp16PcapOptions& options = {});
  Vlp16PcapIndex(const Vlp16PcapIndex&) = delete;
  Vlp16PcapIndex& operator=(const Vlp16PcapIndex&) = delete;

  /// Sweeps in the recording, as Vlp16PcapReader::next() gives them.
  [[nodiscard]] std::size_t size() const { return sweeps_.size(); }
  /// Sweep k without its points (index, times, returns, completeness, packet span).
  [[nodiscard]] const LidarRevolution& sweep(std::size_t k) const { return sweeps_.at(k); }
  /// Sweep k with its points, the same as Vlp16PcapReader::next() gives it. Safe to call from several
  /// threads at once. Throws perennial::InputError naming the file and packet when the file no longer
  /// holds the packet read at construction (changed on disk).
  [[nodiscard]] LidarRevolution revolution(std::size_t k) const;
  /// Counters of the reading (`points` is what the decoding of every sweep makes when on_demand() is false,
  /// else 0).
  [[nodiscard]] const Vlp16PcapStats& stats() const { return stats_; }
  /// true: points are decoded from the file on each revolution() call; false: they were decoded at
  /// construction and are kept.
  [[nodiscard]] bool on_demand() const { return file_reader_.is_open(); }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  Vlp16PcapStats stats_;
  std::vector<LidarRevolution> sweeps_;  // without points (with them when not on demand)
  std::vector<Vlp16PacketRef> packets_;  // every decoded data packet
  Vlp16PacketFile file_reader_;          // the packets read again (closed: not on demand)
};

}  // namespace perennial::sensor
