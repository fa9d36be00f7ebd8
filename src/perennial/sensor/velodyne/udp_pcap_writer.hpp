#pragma once
// Writes UDP datagrams into a pcap file (Ethernet or Linux-cooked link layer, IPv4, valid lengths and IP
// checksum). The VLP-16 writer builds on it; tests use it to craft odd recordings (other ports, sizes, links).
#include <cstdint>
#include <filesystem>
#include <span>

namespace perennial::sensor {

enum class PcapLinkType : std::uint8_t { kEthernet, kLinuxCooked };

struct UdpEndpoints {
  std::uint32_t src_ip = 0xC0A801C9;  ///< 192.168.1.201, the VLP-16 factory address
  std::uint32_t dst_ip = 0xFFFFFFFF;  ///< broadcast, the factory destination
  std::uint16_t src_port = 2368;
  std::uint16_t dst_port = 2368;
};

class UdpPcapWriter {
 public:
  /// Throws perennial::InputError naming the file when it cannot be created.
  explicit UdpPcapWriter(const std::filesystem::path& file, PcapLinkType link = PcapLinkType::kEthernet);
  ~UdpPcapWriter();
  UdpPcapWriter(const UdpPcapWriter&) = delete;
  UdpPcapWriter& operator=(const UdpPcapWriter&) = delete;

  /// One datagram with pcap record time stamp_s (UNIX seconds, kept to the microsecond).
  void write(double stamp_s, std::span<const std::uint8_t> payload, const UdpEndpoints& endpoints = {});
  void close();
  [[nodiscard]] std::size_t records_written() const { return records_; }

 private:
  void* pcap_ = nullptr;    // pcap_t*, kept opaque so libpcap stays a private dependency
  void* dumper_ = nullptr;  // pcap_dumper_t*
  PcapLinkType link_;
  std::size_t records_ = 0;
  std::filesystem::path file_;
};

}  // namespace perennial::sensor
