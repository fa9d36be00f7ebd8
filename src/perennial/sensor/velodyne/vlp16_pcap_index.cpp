#include "perennial/sensor/velodyne/vlp16_pcap_index.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <span>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

Vlp16PcapIndex::Vlp16PcapIndex(const std::filesystem::path& file, const Vlp16PcapOptions& options)
    : file_(file), decoder_(options.decoder) {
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
  if (offsets) fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  // Packets are found again where the pcap reader saw them (checked here on a sample, and on every packet
  // read later): the same checks pass and the same timestamp is there (the block flags every 100 bytes
  // make a wrong offset fail).
  std::vector<std::size_t> sample;
  for (std::size_t i = 0; i < packets_.size(); i += 509) sample.push_back(i);
  if (!packets_.empty()) sample.push_back(packets_.size() - 1);
  std::vector<std::uint8_t> buffer;
  for (const std::size_t i : sample)
    if (fd_ >= 0 && !(read_packets(i, i + 1, buffer) && same_packet(payload_in(buffer, i, i), i))) {
      ::close(fd_);
      fd_ = -1;
    }
  if (fd_ >= 0) return;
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

Vlp16PcapIndex::~Vlp16PcapIndex() {
  if (fd_ >= 0) ::close(fd_);
}

bool Vlp16PcapIndex::read_packets(std::size_t first, std::size_t end,
                                  std::vector<std::uint8_t>& buffer) const {
  const std::uint64_t from = packets_[first].payload_offset;
  const std::uint64_t to = packets_[end - 1].payload_offset + vlp16::kPacketSize;
  if (to < from) return false;  // packets out of file order cannot happen in a pcap read front to back
  buffer.resize(static_cast<std::size_t>(to - from));
  std::size_t done = 0;
  while (done < buffer.size()) {  // pread is thread-safe: it takes the offset and leaves the file position
    const ssize_t n =
        ::pread(fd_, buffer.data() + done, buffer.size() - done, static_cast<off_t>(from + done));
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

std::span<const std::uint8_t> Vlp16PcapIndex::payload_in(const std::vector<std::uint8_t>& buffer,
                                                         std::size_t first, std::size_t i) const {
  return {buffer.data() + (packets_[i].payload_offset - packets_[first].payload_offset), vlp16::kPacketSize};
}

bool Vlp16PcapIndex::same_packet(std::span<const std::uint8_t> payload, std::size_t i) const {
  return decoder_.check(payload) == PacketStatus::kOk &&
         Vlp16Decoder::packet_us_past_hour(payload) == packets_[i].us_past_hour;
}

LidarRevolution Vlp16PcapIndex::revolution(std::size_t k) const {
  LidarRevolution out = sweeps_.at(k);
  if (fd_ < 0) return out;  // decoded at construction
  const PacketSpan& span = out.packets;
  const std::size_t end =
      std::min(span.end_sequence > 0 ? span.end_packet + 1 : span.end_packet, packets_.size());
  if (span.first_packet >= end) return out;
  std::vector<std::uint8_t> buffer;  // the sweep's packets, one read (a VLP-16 turn is ~75 packets, 90 kB)
  if (!read_packets(span.first_packet, end, buffer))
    throw InputError(fmt::format("{}: packet {}: cannot be read again (the file is shorter now?)",
                                 file_.string(), packets_[span.first_packet].record));
  std::vector<LidarPoint> points;
  std::vector<SequenceStart> sequences;
  points.reserve(800);
  sequences.reserve(vlp16::kSequencesPerPacket);
  for (std::size_t i = span.first_packet; i < end; ++i) {
    const std::uint32_t from = i == span.first_packet ? span.first_sequence : 0;
    const std::uint32_t to =
        i == span.end_packet ? span.end_sequence : std::numeric_limits<std::uint32_t>::max();
    const Vlp16PacketRef& p = packets_[i];
    const std::span<const std::uint8_t> payload = payload_in(buffer, span.first_packet, i);
    if (!same_packet(payload, i))
      throw InputError(fmt::format("{}: packet {}: not the packet read before (the file changed?)",
                                   file_.string(), p.record));
    points.clear();
    sequences.clear();
    decoder_.decode(payload, p.time, points, &sequences);
    // The assembler's cut: the points of sequences [from, to), contiguous in firing order.
    const std::size_t a = from < sequences.size() ? sequences[from].first_point : points.size();
    const std::size_t b = to < sequences.size() ? sequences[to].first_point : points.size();
    out.points.insert(out.points.end(), points.begin() + static_cast<std::ptrdiff_t>(a),
                      points.begin() + static_cast<std::ptrdiff_t>(b));
  }
  return out;
}

}  // namespace perennial::sensor
