#include "perennial/sensor/velodyne/udp_pcap_writer.hpp"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <cmath>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

constexpr std::size_t kEthernetHeader = 14;
constexpr std::size_t kCookedHeader = 16;
constexpr std::size_t kIpHeader = 20;
constexpr std::size_t kUdpHeader = 8;

void put_be16(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>((v >> 8) & 0xFF);
  p[1] = static_cast<std::uint8_t>(v & 0xFF);
}
void put_be32(std::uint8_t* p, std::uint32_t v) {
  put_be16(p, v >> 16);
  put_be16(p + 2, v & 0xFFFF);
}

// RFC 791 header checksum: one's complement of the one's-complement sum of the 16-bit words.
std::uint16_t ip_checksum(const std::uint8_t* header, std::size_t size) {
  std::uint32_t sum = 0;
  for (std::size_t i = 0; i + 1 < size; i += 2) sum += static_cast<std::uint32_t>((header[i] << 8) | header[i + 1]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum & 0xFFFF);
}

}  // namespace

UdpPcapWriter::UdpPcapWriter(const std::filesystem::path& file, PcapLinkType link) : link_(link), file_(file) {
  const int dlt = link == PcapLinkType::kEthernet ? DLT_EN10MB : DLT_LINUX_SLL;
  pcap_t* pcap = pcap_open_dead(dlt, 65535);
  if (pcap == nullptr) throw InputError(fmt::format("{}: cannot create a pcap handle", file.string()));
  pcap_dumper_t* dumper = pcap_dump_open(pcap, file.c_str());
  if (dumper == nullptr) {
    const std::string why = pcap_geterr(pcap);
    pcap_close(pcap);
    throw InputError(fmt::format("{}: cannot write pcap file: {}", file.string(), why));
  }
  pcap_ = pcap;
  dumper_ = dumper;
}

UdpPcapWriter::~UdpPcapWriter() { close(); }

void UdpPcapWriter::close() {
  if (dumper_ != nullptr) pcap_dump_close(static_cast<pcap_dumper_t*>(dumper_));
  if (pcap_ != nullptr) pcap_close(static_cast<pcap_t*>(pcap_));
  dumper_ = nullptr;
  pcap_ = nullptr;
}

void UdpPcapWriter::write(double stamp_s, std::span<const std::uint8_t> payload, const UdpEndpoints& ep) {
  if (dumper_ == nullptr) throw InputError(fmt::format("{}: write after close", file_.string()));
  const std::size_t link_size = link_ == PcapLinkType::kEthernet ? kEthernetHeader : kCookedHeader;
  std::vector<std::uint8_t> frame(link_size + kIpHeader + kUdpHeader + payload.size(), 0);
  std::uint8_t* p = frame.data();
  if (link_ == PcapLinkType::kEthernet) {
    for (int i = 0; i < 6; ++i) p[i] = 0xFF;                         // broadcast destination MAC
    const std::uint8_t src_mac[6] = {0x60, 0x76, 0x88, 0x00, 0x00, 0x01};  // Velodyne OUI 60:76:88
    std::copy(src_mac, src_mac + 6, p + 6);
    put_be16(p + 12, 0x0800);
  } else {
    put_be16(p + 0, 1);   // packet type: broadcast
    put_be16(p + 2, 1);   // ARPHRD_ETHER
    put_be16(p + 4, 6);   // address length
    const std::uint8_t src_mac[6] = {0x60, 0x76, 0x88, 0x00, 0x00, 0x01};
    std::copy(src_mac, src_mac + 6, p + 6);
    put_be16(p + 14, 0x0800);
  }
  std::uint8_t* ip = p + link_size;
  const auto ip_total = static_cast<std::uint32_t>(kIpHeader + kUdpHeader + payload.size());
  ip[0] = 0x45;  // IPv4, 5 words of header
  put_be16(ip + 2, ip_total);
  put_be16(ip + 4, static_cast<std::uint32_t>(records_ & 0xFFFF));  // identification
  put_be16(ip + 6, 0x4000);                                         // don't fragment
  ip[8] = 255;                                                      // TTL
  ip[9] = 17;                                                       // UDP
  put_be32(ip + 12, ep.src_ip);
  put_be32(ip + 16, ep.dst_ip);
  put_be16(ip + 10, ip_checksum(ip, kIpHeader));
  std::uint8_t* udp = ip + kIpHeader;
  put_be16(udp + 0, ep.src_port);
  put_be16(udp + 2, ep.dst_port);
  put_be16(udp + 4, static_cast<std::uint32_t>(kUdpHeader + payload.size()));
  // UDP checksum 0 = "not computed", valid over IPv4 (the sensor itself sends 0).
  std::copy(payload.begin(), payload.end(), udp + kUdpHeader);

  const auto us = static_cast<long long>(std::llround(stamp_s * 1e6));
  pcap_pkthdr header{};
  header.ts.tv_sec = static_cast<decltype(header.ts.tv_sec)>(us / 1000000);
  header.ts.tv_usec = static_cast<decltype(header.ts.tv_usec)>(us % 1000000);
  header.caplen = static_cast<bpf_u_int32>(frame.size());
  header.len = header.caplen;
  pcap_dump(static_cast<u_char*>(dumper_), &header, frame.data());
  ++records_;
}

}  // namespace perennial::sensor
