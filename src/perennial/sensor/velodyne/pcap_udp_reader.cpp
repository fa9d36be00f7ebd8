#include "perennial/sensor/velodyne/pcap_udp_reader.hpp"

#include <fmt/format.h>
#include <pcap/pcap.h>
#include <spdlog/spdlog.h>

#include <array>
#include <fstream>
#include <string_view>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"

#ifndef DLT_LINUX_SLL2
#define DLT_LINUX_SLL2 276
#endif

namespace perennial::sensor {
namespace {

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>((p[0] << 8) | p[1]); }

constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
constexpr std::uint16_t kEtherTypeVlan = 0x8100;

// Offset of the IPv4 header in a frame, or -1 when the frame carries something else.
long ipv4_offset(int link_type, const std::uint8_t* frame, std::size_t size) {
  switch (link_type) {
    case DLT_EN10MB: {
      if (size < 14) return -1;
      std::size_t off = 12;
      std::uint16_t type = be16(frame + off);
      while (type == kEtherTypeVlan && size >= off + 6) {  // skip 802.1Q tags
        off += 4;
        type = be16(frame + off);
      }
      return type == kEtherTypeIpv4 ? static_cast<long>(off + 2) : -1;
    }
    case DLT_LINUX_SLL:
      return size >= 16 && be16(frame + 14) == kEtherTypeIpv4 ? 16 : -1;
    case DLT_LINUX_SLL2:
      return size >= 20 && be16(frame) == kEtherTypeIpv4 ? 20 : -1;
    case DLT_RAW:
#ifdef DLT_IPV4
    case DLT_IPV4:
#endif
      return size >= 1 && (frame[0] >> 4) == 4 ? 0 : -1;
    default:
      return -1;
  }
}

}  // namespace

PcapUdpReader::PcapUdpReader(const std::filesystem::path& file) : file_(file) {
  io::require_regular_file(file, "pcap");
  char err[PCAP_ERRBUF_SIZE] = {0};
  pcap_t* pcap = pcap_open_offline_with_tstamp_precision(file.c_str(), PCAP_TSTAMP_PRECISION_MICRO, err);
  if (pcap == nullptr) throw InputError(fmt::format("{}: cannot open pcap: {}", file.string(), err));
  link_type_ = pcap_datalink(pcap);
  if (link_type_ != DLT_EN10MB && link_type_ != DLT_LINUX_SLL && link_type_ != DLT_LINUX_SLL2 &&
      link_type_ != DLT_RAW
#ifdef DLT_IPV4
      && link_type_ != DLT_IPV4
#endif
  ) {
    const char* name = pcap_datalink_val_to_name(link_type_);
    pcap_close(pcap);
    throw InputError(
        fmt::format("{}: unsupported pcap link type {} ({})", file.string(), link_type_, name ? name : "?"));
  }
  pcap_ = pcap;
  // The magic numbers of a classic pcap (micro- or nanosecond stamps, either byte order): a 24-byte file
  // header, then records of a 16-byte header and the captured bytes. pcapng blocks are laid out otherwise.
  std::array<unsigned char, 4> m{};
  std::ifstream magic(file, std::ios::binary);
  if (magic.read(reinterpret_cast<char*>(m.data()), 4)) {
    const std::uint32_t le = m[0] | (m[1] << 8) | (m[2] << 16) | (static_cast<std::uint32_t>(m[3]) << 24);
    classic_ = le == 0xa1b2c3d4u || le == 0xd4c3b2a1u || le == 0xa1b23c4du || le == 0x4d3cb2a1u;
  }
}

PcapUdpReader::~PcapUdpReader() {
  if (pcap_ != nullptr) pcap_close(static_cast<pcap_t*>(pcap_));
}

std::optional<UdpDatagram> PcapUdpReader::next() {
  auto* pcap = static_cast<pcap_t*>(pcap_);
  for (;;) {
    pcap_pkthdr* header = nullptr;
    const u_char* frame = nullptr;
    const int rc = pcap_next_ex(pcap, &header, &frame);
    if (rc == PCAP_ERROR_BREAK) return std::nullopt;  // end of file
    if (rc != 1 && !truncated_ &&
        std::string_view(pcap_geterr(pcap)).find("truncated") != std::string_view::npos) {
      // The file ends inside its last record: a recorder killed mid-write. Every complete record is kept.
      // (A record claiming an impossible length is corruption, reported below.)
      truncated_ = true;
      spdlog::warn(
          "{}: packet {}: the file ends inside this record (the recorder stopped mid-write?); the {} "
          "complete records before it are used ({})",
          file_.string(), records_ + 1, records_, pcap_geterr(pcap));
      return std::nullopt;
    }
    if (truncated_) return std::nullopt;
    if (rc != 1)
      throw InputError(fmt::format("{}: packet {}: cannot read pcap record ({})", file_.string(),
                                   records_ + 1, pcap_geterr(pcap)));
    ++records_;
    const std::size_t size = header->caplen;
    const std::uint64_t frame_offset = next_record_ + 16;
    next_record_ = frame_offset + size;
    // libpcap cuts a record longer than the snap length to it and skips the rest: its length in the file
    // is then unknown, and so are the offsets from here on.
    if (size >= static_cast<std::size_t>(pcap_snapshot(pcap))) classic_ = false;
    const long ip_off = ipv4_offset(link_type_, frame, size);
    if (ip_off < 0 || size < static_cast<std::size_t>(ip_off) + 20) {
      ++non_udp_;
      continue;
    }
    const std::uint8_t* ip = frame + ip_off;
    const std::size_t ihl = static_cast<std::size_t>(ip[0] & 0x0F) * 4;
    const bool fragment = (be16(ip + 6) & 0x3FFF) != 0;  // more-fragments flag or a fragment offset
    const std::size_t udp_off = static_cast<std::size_t>(ip_off) + ihl;
    if ((ip[0] >> 4) != 4 || ihl < 20 || ip[9] != 17 || fragment || size < udp_off + 8) {
      ++non_udp_;
      continue;
    }
    const std::uint8_t* udp = frame + udp_off;
    const std::size_t udp_len = be16(udp + 4);
    const std::size_t claimed = udp_len >= 8 ? udp_len - 8 : 0;
    const std::size_t captured = std::min(claimed, size - udp_off - 8);  // a short snaplen cuts payloads
    UdpDatagram d;
    d.record = records_;
    d.record_time_s = static_cast<double>(header->ts.tv_sec) + static_cast<double>(header->ts.tv_usec) * 1e-6;
    d.src_port = be16(udp);
    d.dst_port = be16(udp + 2);
    d.payload = {udp + 8, captured};
    if (classic_) d.payload_offset = frame_offset + (udp + 8 - frame);
    return d;
  }
}

}  // namespace perennial::sensor
