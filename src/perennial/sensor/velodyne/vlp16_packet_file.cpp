#include "perennial/sensor/velodyne/vlp16_packet_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <limits>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

Vlp16PacketFile::Vlp16PacketFile(const std::filesystem::path& file, const Vlp16DecoderOptions& decoder)
    : file_(file), decoder_(decoder), fd_(::open(file.c_str(), O_RDONLY | O_CLOEXEC)) {}

Vlp16PacketFile::~Vlp16PacketFile() { close(); }

void Vlp16PacketFile::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool Vlp16PacketFile::read(std::span<const Vlp16PacketRef> packets, std::vector<std::uint8_t>& buffer) const {
  if (fd_ < 0 || packets.empty()) return false;
  const std::uint64_t from = packets.front().payload_offset;
  const std::uint64_t to = packets.back().payload_offset + vlp16::kPacketSize;
  if (from == UdpDatagram::kNoOffset || packets.back().payload_offset == UdpDatagram::kNoOffset) return false;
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

std::span<const std::uint8_t> Vlp16PacketFile::payload_in(const std::vector<std::uint8_t>& buffer,
                                                          std::span<const Vlp16PacketRef> packets,
                                                          std::size_t i) {
  return {buffer.data() + (packets[i].payload_offset - packets[0].payload_offset), vlp16::kPacketSize};
}

bool Vlp16PacketFile::same_packet(std::span<const std::uint8_t> payload, const Vlp16PacketRef& packet) const {
  return decoder_.check(payload) == PacketStatus::kOk &&
         Vlp16Decoder::packet_us_past_hour(payload) == packet.us_past_hour;
}

bool Vlp16PacketFile::holds(std::span<const Vlp16PacketRef> packets) const {
  std::vector<std::uint8_t> buffer;
  for (std::size_t i = 0; i < packets.size(); ++i)
    if (!(read(packets.subspan(i, 1), buffer) &&
          same_packet(payload_in(buffer, packets.subspan(i, 1), 0), packets[i])))
      return false;
  return true;
}

LidarRevolution Vlp16PacketFile::decode(LidarRevolution out, std::span<const Vlp16PacketRef> packets,
                                        std::size_t first) const {
  const PacketSpan& span = out.packets;
  const std::size_t end =
      std::min(span.end_sequence > 0 ? span.end_packet + 1 : span.end_packet, first + packets.size());
  if (span.first_packet >= end) return out;
  if (span.first_packet < first)
    throw InputError(
        fmt::format("{}: packet {} of the sweep is no longer held", file_.string(), span.first_packet));
  const std::span<const Vlp16PacketRef> own =
      packets.subspan(span.first_packet - first, end - span.first_packet);
  std::vector<std::uint8_t> buffer;  // the sweep's packets, one read (a VLP-16 turn is ~75 packets, 90 kB)
  if (!read(own, buffer))
    throw InputError(fmt::format("{}: packet {}: cannot be read again (the file is shorter now?)",
                                 file_.string(), own.front().record));
  std::vector<LidarPoint> points;
  std::vector<SequenceStart> sequences;
  points.reserve(800);
  sequences.reserve(vlp16::kSequencesPerPacket);
  for (std::size_t j = 0; j < own.size(); ++j) {
    const std::size_t i = span.first_packet + j;
    const std::uint32_t from = i == span.first_packet ? span.first_sequence : 0;
    const std::uint32_t to =
        i == span.end_packet ? span.end_sequence : std::numeric_limits<std::uint32_t>::max();
    const Vlp16PacketRef& p = own[j];
    const std::span<const std::uint8_t> payload = payload_in(buffer, own, j);
    if (!same_packet(payload, p))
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
