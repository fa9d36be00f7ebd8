#pragma once
// Reads the UDP datagrams of a pcap file (libpcap): Ethernet (with or without an 802.1Q tag),
// Linux cooked (SLL and SLL2) and raw IPv4 link layers. Anything that is not an unfragmented IPv4/UDP
// datagram is skipped and counted.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>

namespace perennial::sensor {

struct UdpDatagram {
  std::size_t record = 0;      ///< 1-based record number in the file (the "packet number" of error messages)
  double record_time_s = 0.0;  ///< pcap capture time, UNIX seconds
  std::uint16_t src_port = 0;
  std::uint16_t dst_port = 0;
  std::span<const std::uint8_t> payload;  ///< valid until the next call to next(); only the captured bytes
  /// Where the payload starts in the file [bytes] in a classic pcap (each record a 16-byte header and its
  /// captured bytes), so it can be read again from there; kNoOffset in a pcapng file.
  std::uint64_t payload_offset = kNoOffset;
  static constexpr std::uint64_t kNoOffset = ~std::uint64_t{0};
};

class PcapUdpReader {
 public:
  /// Throws perennial::InputError naming the file when it cannot be opened or its link type is unsupported.
  explicit PcapUdpReader(const std::filesystem::path& file);
  ~PcapUdpReader();
  PcapUdpReader(const PcapUdpReader&) = delete;
  PcapUdpReader& operator=(const PcapUdpReader&) = delete;

  /// The next UDP datagram, std::nullopt at the end of the file. A file that ends inside its last record
  /// (a recorder killed mid-write) ends there with a warning naming the file and record (truncated()).
  /// Throws perennial::InputError with the file and record number when a record is unreadable (a length
  /// over libpcap's limit: corruption).
  std::optional<UdpDatagram> next();

  [[nodiscard]] std::size_t records_read() const { return records_; }
  [[nodiscard]] std::size_t non_udp_records() const { return non_udp_; }
  [[nodiscard]] const std::filesystem::path& file() const { return file_; }
  /// Whether the file ended inside a record (the complete records before it were delivered).
  [[nodiscard]] bool truncated() const { return truncated_; }

 private:
  void* pcap_ = nullptr;  // pcap_t*, opaque so libpcap stays a private dependency
  int link_type_ = 0;
  std::size_t records_ = 0;
  std::size_t non_udp_ = 0;
  bool truncated_ = false;
  bool classic_ = false;            // a classic pcap: record offsets are known (UdpDatagram::payload_offset)
  std::uint64_t next_record_ = 24;  // file offset of the next record's header (classic pcap)
  std::filesystem::path file_;
};

}  // namespace perennial::sensor
