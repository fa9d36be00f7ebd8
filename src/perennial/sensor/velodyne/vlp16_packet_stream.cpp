#include "perennial/sensor/velodyne/vlp16_packet_stream.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

// Without points, every laser's window is empty (no return becomes a point, every return is still counted
// in the sweep's extent).
Vlp16DecoderOptions stream_decoder(const Vlp16PcapOptions& options) {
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

Vlp16PacketStream::Vlp16PacketStream(std::string source, const Vlp16PcapOptions& options,
                                     SensorClockPolicy clock)
    : source_(std::move(source)),
      options_(options),
      clock_(clock),
      decoder_(stream_decoder(options)),
      assembler_(options.cut_angle_deg) {
  if (!(options.max_gap_s > 0.0)) throw OptionsError("Vlp16PcapOptions::max_gap_s must be positive");
  points_.reserve(800);
  sequences_.reserve(vlp16::kSequencesPerPacket);
}

void Vlp16PacketStream::skip(std::size_t& counter, unsigned kind, const std::string& what,
                             std::size_t number) {
  if (options_.strict) throw InputError(fmt::format("{}: packet {}: {}", source_, number, what));
  ++counter;
  const unsigned bit = 1u << kind;  // one log line per kind
  if ((warned_ & bit) == 0) {
    warned_ |= bit;
    spdlog::warn("{}: packet {}: {}; skipping such packets (counted in the summary)", source_, number, what);
  }
}

double Vlp16PacketStream::packet_time(std::uint32_t us_past_hour, double receive_time_s) {
  double sensor_s = static_cast<double>(us_past_hour) * 1e-6;
  if (first_time_) {
    first_time_ = false;
    recorder_clock_ = options_.time_source == TimeSource::kRecorder;
    const double off = vlp16_packet_time(us_past_hour, receive_time_s) - receive_time_s;
    if (!recorder_clock_ && std::abs(off) > options_.clock_warning_s) {
      if (clock_ == SensorClockPolicy::kRecorderWhenOff) {
        recorder_clock_ = true;
        spdlog::warn(
            "{}: the sensor clock is {:.3f} s off the receive stamps (not GPS-synchronized): the points "
            "take the recorder's clock",
            source_, off);
      } else {
        spdlog::warn(
            "{}: the sensor clock is {:.3f} s off the recorder's (not GPS-synchronized?); "
            "the recorder's clock aligns it (pcap export --time-source recorder)",
            source_, off);
      }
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

std::optional<double> Vlp16PacketStream::add(std::span<const std::uint8_t> payload, double receive_time_s,
                                             std::size_t number, std::vector<LidarRevolution>& done) {
  const std::size_t before = done.size();
  const PacketStatus status = decoder_.check(payload);
  switch (status) {
    case PacketStatus::kOk:
      break;
    case PacketStatus::kWrongSize:
      skip(stats_.wrong_size, 0, "payload is not 1206 bytes (not a VLP-16 data packet)", number);
      return std::nullopt;
    case PacketStatus::kOtherModel: {
      const std::uint8_t id = payload[vlp16::kFactoryOffset];
      const std::string_view model = vlp16::model_name(id);
      skip(stats_.other_model, 1,
           model.empty()
               ? fmt::format("factory byte 0x{:02x} is not a VLP-16 (0x22)", id)
               : fmt::format("factory byte 0x{:02x} is a Velodyne {}, not a VLP-16 (0x22)", id, model),
           number);
      ++stats_.other_models[id];
      return std::nullopt;
    }
    case PacketStatus::kReturnModeMismatch:
      throw InputError(fmt::format(
          "{}: packet {}: recorded in return mode 0x{:02x}, which cannot give the requested returns", source_,
          number, payload[vlp16::kReturnModeOffset]));
    default:
      skip(stats_.malformed, 2, describe(status), number);
      return std::nullopt;
  }
  const std::uint32_t us = Vlp16Decoder::packet_us_past_hour(payload);
  if (us >= 3'600'000'000u) {
    skip(stats_.malformed, 2, "timestamp is more than an hour", number);
    return std::nullopt;
  }
  const double t = packet_time(us, receive_time_s);
  if (previous_time_) {
    const double dt = t - *previous_time_;
    // A receive stamp off by half an hour or more moves a packet by whole hours (the sensor clock gives the
    // time past the hour): kept, it would make every later packet look older and drop the rest of the
    // drive. It is skipped; a next packet stamped like it confirms a real jump (the recording resumed).
    if (!recorder_clock_ && dt > 1800.0) {
      const bool confirmed = jumped_receive_s_ && receive_time_s >= *jumped_receive_s_ &&
                             receive_time_s - *jumped_receive_s_ < 1.0;
      if (!confirmed) {
        jumped_receive_s_ = receive_time_s;
        skip(stats_.malformed, 4, fmt::format("time jumps {:.0f} s ahead (a corrupt record time?)", dt),
             number);
        return std::nullopt;
      }
    }
    if (dt <= 0.0) {
      skip(stats_.time_backwards, 3, fmt::format("time goes back by {:.6f} s", -dt), number);
      return std::nullopt;
    }
    if (dt > options_.max_gap_s) {
      ++stats_.gaps;
      spdlog::warn("{}: packet {}: {:.6f} s gap in the data; the sweep in progress is incomplete", source_,
                   number, dt);
      assembler_.interrupt(done);
    }
  }
  previous_time_ = t;
  jumped_receive_s_.reset();
  points_.clear();
  sequences_.clear();
  decoder_.decode(payload, t, points_, &sequences_);
  ++stats_.data_packets;
  stats_.points += points_.size();
  for (const SequenceStart& q : sequences_) stats_.returns += q.returns;
  assembler_.add(points_, sequences_, done);
  stats_.revolutions += done.size() - before;
  return t;
}

void Vlp16PacketStream::finish(std::vector<LidarRevolution>& done) {
  const std::size_t before = done.size();
  assembler_.finish(done);
  stats_.revolutions += done.size() - before;
}

}  // namespace perennial::sensor
