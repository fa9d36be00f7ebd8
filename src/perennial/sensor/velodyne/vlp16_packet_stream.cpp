#include "perennial/sensor/velodyne/vlp16_packet_stream.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::sensor {

Vlp16PacketStream::Vlp16PacketStream(std::string source, const Vlp16PcapOptions& options)
    : source_(std::move(source)),
      options_(options),
      decoder_(options.decoder),
      assembler_(options.cut_angle_deg) {
  if (!(options.max_gap_s > 0.0)) throw OptionsError("Vlp16PcapOptions::max_gap_s must be positive");
  points_.reserve(800);
  sequences_.reserve(vlp16::kSequencesPerPacket);
}

void Vlp16PacketStream::skip(std::size_t& counter, const std::string& what) {
  if (options_.strict) throw InputError(fmt::format("{}: packet {}: {}", source_, stats_.records, what));
  ++counter;
  if (!warned_) {  // one line for the stream; the counts go to the summary
    warned_ = true;
    spdlog::warn("{}: packet {}: {}; skipping such packets (counted in the summary)", source_, stats_.records,
                 what);
  }
}

double Vlp16PacketStream::packet_time(std::uint32_t us_past_hour, double receive_time_s) {
  double sensor_s = static_cast<double>(us_past_hour) * 1e-6;
  if (first_time_) {
    first_time_ = false;
    recorder_clock_ = options_.time_source == TimeSource::kRecorder;
    if (!recorder_clock_ &&
        std::abs(vlp16_packet_time(us_past_hour, receive_time_s) - receive_time_s) > options_.clock_warning_s) {
      recorder_clock_ = true;
      spdlog::warn("{}: the sensor clock is {:.3f} s off the receive stamps (not GPS-synchronized): the points "
                   "take the recorder's clock",
                   source_, vlp16_packet_time(us_past_hour, receive_time_s) - receive_time_s);
    }
    recorder_offset_s_ = receive_time_s - sensor_s;
    previous_sensor_s_ = sensor_s;
  }
  if (!recorder_clock_) return vlp16_packet_time(us_past_hour, receive_time_s);
  // Unwrap the hourly counter: a drop of more than half an hour is the next hour.
  sensor_s += 3600.0 * std::round((previous_sensor_s_ - sensor_s) / 3600.0);
  previous_sensor_s_ = sensor_s;
  return sensor_s + recorder_offset_s_;
}

void Vlp16PacketStream::add(std::span<const std::uint8_t> payload, double receive_time_s,
                            std::vector<LidarRevolution>& done) {
  ++stats_.records;
  const std::size_t before = done.size();
  const PacketStatus status = decoder_.check(payload);
  switch (status) {
    case PacketStatus::kOk:
      break;
    case PacketStatus::kWrongSize:
      skip(stats_.wrong_size, fmt::format("payload of {} bytes is not a VLP-16 data packet (1206)", payload.size()));
      return;
    case PacketStatus::kOtherModel:
      if (other_model_byte_ == 0) other_model_byte_ = payload[vlp16::kFactoryOffset];
      skip(stats_.other_model,
           fmt::format("factory byte 0x{:02x} is not a VLP-16 (0x22)", payload[vlp16::kFactoryOffset]));
      return;
    case PacketStatus::kReturnModeMismatch:
      throw InputError(
          fmt::format("{}: packet {}: recorded in return mode 0x{:02x}, which cannot give the requested returns",
                      source_, stats_.records, payload[vlp16::kReturnModeOffset]));
    default:
      skip(stats_.malformed, describe(status));
      return;
  }
  const std::uint32_t us = Vlp16Decoder::packet_us_past_hour(payload);
  if (us >= 3'600'000'000u) {
    skip(stats_.malformed, "timestamp is more than an hour");
    return;
  }
  const double t = packet_time(us, receive_time_s);
  if (has_previous_) {
    const double dt = t - previous_time_;
    if (dt <= 0.0) {
      skip(stats_.time_backwards, fmt::format("time goes back by {:.6f} s", -dt));
      return;
    }
    if (dt > options_.max_gap_s) {
      ++stats_.gaps;
      assembler_.interrupt(done);
    }
  }
  has_previous_ = true;
  previous_time_ = t;
  points_.clear();
  sequences_.clear();
  decoder_.decode(payload, t, points_, &sequences_);
  ++stats_.data_packets;
  stats_.points += points_.size();
  for (const SequenceStart& q : sequences_) stats_.returns += q.returns;
  assembler_.add(points_, sequences_, done);
  stats_.revolutions += done.size() - before;
}

void Vlp16PacketStream::finish(std::vector<LidarRevolution>& done) {
  const std::size_t before = done.size();
  assembler_.finish(done);
  stats_.revolutions += done.size() - before;
}

}  // namespace perennial::sensor
