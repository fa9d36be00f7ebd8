#include "perennial/sensor/velodyne/vlp16_pcap_index.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <span>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

Vlp16PcapIndex::Vlp16PcapIndex(const std::filesystem::path& file, const Vlp16PcapOptions& options)
    : file_(file), file_reader_(file, options.decoder) {
  Vlp16PcapOptions index = options;
  index.make_points = false;
  index.record_packets = true;
  {
    Vlp16PcapReader reader(file, index);
    while (auto sweep = reader.next()) sweeps_.push_back(std::move(*sweep));
    stats_ = reader.stats();
    packets_ = reader.take_packets();  // moved: one table, not two
  }
  const bool offsets = std::all_of(packets_.begin(), packets_.end(), [](const Vlp16PacketRef& p) {
    return p.payload_offset != UdpDatagram::kNoOffset;
  });
  if (!offsets) file_reader_.close();
  // Packets are found again where the pcap reader saw them (checked here on a sample, and on every packet
  // read later): the same checks pass and the same timestamp is there (the block flags every 100 bytes
  // make a wrong offset fail).
  std::vector<std::size_t> sample;
  for (std::size_t i = 0; i < packets_.size(); i += 509) sample.push_back(i);
  if (!packets_.empty()) sample.push_back(packets_.size() - 1);
  const std::span<const Vlp16PacketRef> all(packets_);
  for (const std::size_t i : sample)
    if (file_reader_.is_open() && !file_reader_.holds(all.subspan(i, 1))) file_reader_.close();
  if (file_reader_.is_open()) return;
  // Not a file to read again by offset (pcapng, cut records): decode it all now, as a plain reader would.
  Vlp16PcapReader reader(file, options);
  std::vector<LidarRevolution> full;
  full.reserve(sweeps_.size());
  while (auto sweep = reader.next()) full.push_back(std::move(*sweep));
  if (full.size() != sweeps_.size())
    throw InputError(fmt::format("{}: {} sweeps on a second reading, {} on the first (the file changed?)",
                                 file.string(), full.size(), sweeps_.size()));
  sweeps_ = std::move(full);
  stats_.points = reader.stats().points;
}

LidarRevolution Vlp16PcapIndex::revolution(std::size_t k) const {
  LidarRevolution out = sweeps_.at(k);
  if (!file_reader_.is_open()) return out;  // decoded at construction
  return file_reader_.decode(std::move(out), packets_, 0);
}

}  // namespace perennial::sensor
