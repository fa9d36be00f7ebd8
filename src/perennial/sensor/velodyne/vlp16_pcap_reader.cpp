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
namespace {

// The decoder of a reader: without points, every laser's window is empty (no return becomes a point,
// every return is still counted in the sweep's extent).
Vlp16DecoderOptions reader_decoder(const Vlp16PcapOptions& options) {
  Vlp16DecoderOptions d = options.decoder;
  if (!options.make_points)
    d.laser_windows = LaserRangeWindows{1, std::vector<LaserRangeWindow>(16, {1.0, 0.0})};
  return d;
}

}  // namespace

double vlp16_packet_time(std::uint32_t us_past_hour, double record_time_s) {
  const double hour = std::floor(record_time_s / 3600.0) * 3600.0;
  double t = hour + static_cast<double>(us_past_hour) * 1e-6;
  if (t - record_time_s > 1800.0) t -= 3600.0;
  if (record_time_s - t > 1800.0) t += 3600.0;
  return t;
}

Vlp16PcapReader::Vlp16PcapReader(const std::filesystem::path& file, const Vlp16PcapOptions& options)
    : file_(file),
      options_(options),
      udp_(file),
      decoder_(reader_decoder(options)),
      assembler_(options.cut_angle_deg) {
  if (!(options.max_gap_s > 0.0)) throw OptionsError("Vlp16PcapOptions::max_gap_s must be positive");
  points_.reserve(800);
  sequences_.reserve(vlp16::kSequencesPerPacket);
}

void Vlp16PcapReader::skip(std::size_t& counter, unsigned kind, const std::string& what,
                           const UdpDatagram& d) {
  if (options_.strict) throw InputError(fmt::format("{}: packet {}: {}", file_.string(), d.record, what));
  ++counter;
  const unsigned bit = 1u << kind;  // one log line per kind
  if ((warned_ & bit) == 0) {
    warned_ |= bit;
    spdlog::warn("{}: packet {}: {}; skipping such packets (counted in the summary)", file_.string(),
                 d.record, what);
  }
}

double Vlp16PcapReader::packet_time(std::uint32_t us_past_hour, double record_time_s) {
  if (options_.time_source == TimeSource::kSensor) {
    const double t = vlp16_packet_time(us_past_hour, record_time_s);
    if (!previous_time_ && std::abs(t - record_time_s) > options_.clock_warning_s)
      spdlog::warn(
          "{}: the sensor clock is {:.3f} s off the recorder's (not GPS-synchronized?); "
          "TimeSource::kRecorder aligns it",
          file_.string(), t - record_time_s);
    return t;
  }
  // Unwrap the hourly counter: a drop of more than half an hour is the next hour.
  double sensor_s = static_cast<double>(us_past_hour) * 1e-6;
  if (previous_sensor_s_) {
    const double hours = std::round((*previous_sensor_s_ - sensor_s) / 3600.0);
    sensor_s += 3600.0 * hours;
  } else {
    recorder_offset_s_ = record_time_s - sensor_s;
  }
  previous_sensor_s_ = sensor_s;
  return sensor_s + recorder_offset_s_;
}

bool Vlp16PcapReader::read_packet() {
  for (;;) {
    const std::optional<UdpDatagram> d = udp_.next();
    stats_.records = udp_.records_read();
    stats_.non_udp = udp_.non_udp_records();
    if (!d) return false;
    if (d->dst_port != options_.data_port) {
      ++stats_.other_port;
      continue;
    }
    const PacketStatus status = decoder_.check(d->payload);
    switch (status) {
      case PacketStatus::kOk:
        break;
      case PacketStatus::kWrongSize:
        skip(stats_.wrong_size, 0, "payload is not 1206 bytes (not a VLP-16 data packet)", *d);
        continue;
      case PacketStatus::kOtherModel: {
        const std::uint8_t id = d->payload[vlp16::kFactoryOffset];
        const std::string_view model = vlp16::model_name(id);
        skip(stats_.other_model, 1,
             model.empty()
                 ? fmt::format("factory byte 0x{:02x} is not a VLP-16 (0x22)", id)
                 : fmt::format("factory byte 0x{:02x} is a Velodyne {}, not a VLP-16 (0x22)", id, model),
             *d);
        ++stats_.other_models[id];
        continue;
      }
      case PacketStatus::kReturnModeMismatch:
        throw InputError(fmt::format(
            "{}: packet {}: recorded in return mode 0x{:02x}, which cannot give the requested returns",
            file_.string(), d->record, d->payload[vlp16::kReturnModeOffset]));
      default:
        skip(stats_.malformed, 2, describe(status), *d);
        continue;
    }
    const std::uint32_t us = Vlp16Decoder::packet_us_past_hour(d->payload);
    if (us >= 3'600'000'000u) {
      skip(stats_.malformed, 2, "timestamp is more than an hour", *d);
      continue;
    }
    const double t = packet_time(us, d->record_time_s);
    if (previous_time_) {
      const double dt = t - *previous_time_;
      if (dt <= 0.0) {
        skip(stats_.time_backwards, 3, fmt::format("time goes back by {:.6f} s", -dt), *d);
        continue;
      }
      if (dt > options_.max_gap_s) {
        ++stats_.gaps;
        spdlog::warn("{}: packet {}: {:.6f} s gap in the data; the sweep in progress is incomplete",
                     file_.string(), d->record, dt);
        assembler_.interrupt(ready_);
      }
    }
    previous_time_ = t;
    if (options_.record_packets) packets_.push_back({d->payload_offset, d->record, t, us});
    points_.clear();
    sequences_.clear();
    decoder_.decode(d->payload, t, points_, &sequences_);
    ++stats_.data_packets;
    stats_.points += points_.size();
    for (const SequenceStart& q : sequences_) stats_.returns += q.returns;
    assembler_.add(points_, sequences_, ready_);
    return true;
  }
}

std::optional<LidarRevolution> Vlp16PcapReader::next() {
  while (ready_next_ >= ready_.size()) {
    ready_.clear();
    ready_next_ = 0;
    if (finished_) return std::nullopt;
    if (!read_packet()) {
      if (stats_.data_packets == 0)
        throw InputError(no_vlp16_data_message(file_, stats_, options_.data_port));
      if (stats_.other_model > 0)  // the first was logged as it came; this is the count
        spdlog::warn("{}: {} data packets of other sensor models skipped", file_.string(),
                     stats_.other_model);
      assembler_.finish(ready_);
      finished_ = true;
    }
  }
  ++stats_.revolutions;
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
