#pragma once
// VLP-16 data packets that arrive as messages (a ROS velodyne_msgs/VelodyneScan, one revolution's packets
// with their receive times) into revolutions, with the pcap reader's checks: each packet checked, its time
// from the sensor's microseconds past the hour and the hour of its receive time, a packet going back in
// time skipped, a jump over max_gap_s cutting the sweep in progress.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "perennial/sensor/velodyne/revolution_assembler.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::sensor {

class Vlp16PacketStream {
 public:
  /// `source` names the input in messages ("<bag>:/velodyne_packets"). Uses options.decoder,
  /// cut_angle_deg, max_gap_s, strict, time_source and clock_warning_s; packets come already selected (no
  /// ports). With kSensor, a sensor clock farther than clock_warning_s from the first packet's receive time
  /// (a sensor without GPS sync) switches to kRecorder, with a warning: a recording's streams share the
  /// recorder's clock.
  Vlp16PacketStream(std::string source, const Vlp16PcapOptions& options = {});

  /// One packet received at `receive_time_s`; finished sweeps are appended to `done`. Throws
  /// perennial::InputError on a return-mode mismatch (or, strict, on any packet that is skipped).
  void add(std::span<const std::uint8_t> payload, double receive_time_s, std::vector<LidarRevolution>& done);
  /// End of the recording: the sweep in progress ends (incomplete).
  void finish(std::vector<LidarRevolution>& done);

  /// Counters as the pcap reader keeps them (records = packets given).
  [[nodiscard]] const Vlp16PcapStats& stats() const { return stats_; }
  /// The factory byte of the first packet that was not a VLP-16 (0 if none): to name what was found.
  [[nodiscard]] std::uint8_t other_model_byte() const { return other_model_byte_; }
  /// Whether the points are on the recorder's clock (asked, or switched to).
  [[nodiscard]] bool recorder_clock() const { return recorder_clock_; }

 private:
  void skip(std::size_t& counter, const std::string& what);
  double packet_time(std::uint32_t us_past_hour, double receive_time_s);

  std::string source_;
  Vlp16PcapOptions options_;
  Vlp16Decoder decoder_;
  RevolutionAssembler assembler_;
  Vlp16PcapStats stats_;
  std::vector<LidarPoint> points_;
  std::vector<SequenceStart> sequences_;
  bool has_previous_ = false;
  double previous_time_ = 0.0;
  std::uint8_t other_model_byte_ = 0;
  bool warned_ = false;
  bool first_time_ = true;
  bool recorder_clock_ = false;       // kRecorder, asked or switched to
  double previous_sensor_s_ = 0.0;    // unwrapped sensor clock of the previous packet (recorder clock)
  double recorder_offset_s_ = 0.0;    // receive time - unwrapped sensor clock (recorder clock)

};

}  // namespace perennial::sensor
