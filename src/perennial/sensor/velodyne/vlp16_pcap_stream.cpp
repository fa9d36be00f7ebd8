#include "perennial/sensor/velodyne/vlp16_pcap_stream.hpp"

#include <fmt/format.h>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

Vlp16PcapOptions indexing(Vlp16PcapOptions o) {
  o.make_points = false;
  o.record_packets = true;
  return o;
}

}  // namespace

Vlp16PcapStream::Vlp16PcapStream(const std::filesystem::path& file, const Vlp16PcapOptions& options)
    : file_(file), options_(options), reader_(file, indexing(options)), packets_(file, options.decoder) {}

std::optional<LidarRevolution> Vlp16PcapStream::next() {
  if (sweep_) reader_.forget_packets_before(sweep_->packets.first_packet);
  sweep_ = reader_.next();
  if (!sweep_) {
    if (full_ && full_->next())
      throw InputError(fmt::format(
          "{}: more sweeps on a second reading than on the first (the file changed?)", file_.string()));
    return std::nullopt;
  }
  if (first_) {  // the packets must be found again where they were read, else decode as they come
    first_ = false;
    const auto& held = reader_.packets();
    const std::size_t from = sweep_->packets.first_packet - reader_.packets_first();
    if (!packets_.holds(std::span(held).subspan(std::min(from, held.size())))) {
      packets_.close();
      full_ = std::make_unique<Vlp16PcapReader>(file_, options_);
    }
  }
  if (full_) {
    std::optional<LidarRevolution> with_points = full_->next();
    if (!with_points)
      throw InputError(fmt::format(
          "{}: fewer sweeps on a second reading than on the first (the file changed?)", file_.string()));
    LidarRevolution out = *sweep_;
    sweep_ = std::move(*with_points);
    return out;
  }
  return sweep_;
}

LidarRevolution Vlp16PcapStream::points() const {
  if (!sweep_) throw std::logic_error("Vlp16PcapStream::points(): no current sweep");
  if (full_) return *sweep_;
  const auto& held = reader_.packets();
  return packets_.decode(*sweep_, std::span(held), reader_.packets_first());
}

const Vlp16PcapStats& Vlp16PcapStream::stats() const {
  stats_ = reader_.stats();
  if (full_) stats_.points = full_->stats().points;
  return stats_;
}

}  // namespace perennial::sensor
