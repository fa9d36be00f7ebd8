#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <string_view>
#include <utility>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

Vlp16PcapReader::Vlp16PcapReader(const std::filesystem::path& file, const Vlp16PcapOptions& options)
    : file_(file), options_(options), udp_(file), stream_(file.string(), options, SensorClockPolicy::kWarn) {
  // The packet table holds every data packet of the drive: sized once from the file (a VLP-16 data record
  // takes at least 1250 bytes: 16 of pcap header, 28 of IP/UDP, 1206 of payload), not grown by doubling.
  if (options_.record_packets) {
    std::error_code ec;
    const std::uintmax_t bytes = std::filesystem::file_size(file, ec);
    if (!ec) packets_.reserve(static_cast<std::size_t>(bytes / 1250 + 16));
  }
}

const Vlp16PcapStats& Vlp16PcapReader::stats() const {
  stats_ = stream_.stats();
  stats_.records = udp_.records_read();
  stats_.non_udp = udp_.non_udp_records();
  stats_.other_port = other_port_;
  stats_.revolutions = revolutions_;  // those returned by next()
  return stats_;
}

void Vlp16PcapReader::forget_packets_before(std::size_t first) {
  if (first <= packets_first_) return;
  const std::size_t n = std::min(first - packets_first_, packets_.size());
  packets_.erase(packets_.begin(), packets_.begin() + static_cast<std::ptrdiff_t>(n));
  packets_first_ += n;
  // The table was sized for the whole file (constructor): a window of it needs a sweep's worth.
  if (packets_.capacity() > 4 * packets_.size() + 1024) packets_.shrink_to_fit();
}

bool Vlp16PcapReader::read_packet() {
  for (;;) {
    const std::optional<UdpDatagram> d = udp_.next();
    if (!d) return false;
    if (d->dst_port != options_.data_port) {
      ++other_port_;
      continue;
    }
    const std::optional<double> t = stream_.add(d->payload, d->record_time_s, d->record, ready_);
    if (!t) continue;
    if (options_.record_packets)
      packets_.push_back({d->payload_offset, d->record, *t, Vlp16Decoder::packet_us_past_hour(d->payload)});
    return true;
  }
}

std::optional<LidarRevolution> Vlp16PcapReader::next() {
  while (ready_next_ >= ready_.size()) {
    ready_.clear();
    ready_next_ = 0;
    if (finished_) return std::nullopt;
    if (!read_packet()) {
      stream_.finish(ready_);
      if (stream_.stats().data_packets == 0)
        throw InputError(no_vlp16_data_message(file_, stats(), options_.data_port));
      if (stream_.stats().other_model > 0)  // the first was logged as it came; this is the count
        spdlog::warn("{}: {} data packets of other sensor models skipped", file_.string(),
                     stream_.stats().other_model);
      finished_ = true;
    }
  }
  ++revolutions_;
  return std::move(ready_[ready_next_++]);
}

std::string no_vlp16_data_message(const std::filesystem::path& file, const Vlp16PcapStats& s,
                                  std::uint16_t data_port) {
  const auto packets = [](std::size_t n) { return fmt::format("{} data packet{}", n, n == 1 ? "" : "s"); };
  if (!s.other_models.empty()) {  // another sensor's recording: name it
    std::vector<std::pair<std::uint8_t, std::size_t>> models(s.other_models.begin(), s.other_models.end());
    std::stable_sort(models.begin(), models.end(),
                     [](const auto& a, const auto& b) { return a.second > b.second; });
    std::string found;  // the most packets first
    for (const auto& [id, n] : models) {
      const std::string_view model = vlp16::model_name(id);
      found += fmt::format(
          "{}{} of {} (factory byte 0x{:02x})", found.empty() ? "" : ", ", packets(n),
          model.empty() ? std::string("an unknown model") : fmt::format("a Velodyne {}", model), id);
    }
    return fmt::format("{}: {}: perennial decodes VLP-16 packets only", file.string(), found);
  }
  if (s.skipped() > 0)
    return fmt::format(
        "{}: none of the {} UDP datagrams on port {} is a VLP-16 data packet ({} not 1206 bytes, {} "
        "malformed)",
        file.string(), s.skipped(), data_port, s.wrong_size, s.malformed);
  if (s.records == 0) return fmt::format("{}: the capture holds no packets", file.string());
  return fmt::format(
      "{}: no VLP-16 data: no UDP datagram to port {} in its {} records ({} UDP to other ports, {} not "
      "IPv4/UDP)",
      file.string(), data_port, s.records, s.other_port, s.non_udp);
}

std::vector<LidarRevolution> read_vlp16_pcap(const std::filesystem::path& file,
                                             const Vlp16PcapOptions& options, Vlp16PcapStats* stats) {
  Vlp16PcapReader reader(file, options);
  std::vector<LidarRevolution> out;
  while (auto rev = reader.next()) out.push_back(std::move(*rev));
  if (stats != nullptr) *stats = reader.stats();
  return out;
}

}  // namespace perennial::sensor
