#pragma once
// VLP-16 data packets into revolutions, whatever carries them (a pcap's UDP datagrams, the packets of a ROS
// velodyne_msgs/VelodyneScan): each packet checked, its time from the sensor's microseconds past the hour
// and the hour of its receive time, a packet going back in time skipped, a jump over max_gap_s cutting
// the sweep in progress. Skips are counted and logged once per kind (or, strict, thrown).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "perennial/sensor/velodyne/revolution_assembler.hpp"
#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

namespace perennial::sensor {

/// Where absolute time comes from. Both keep the sensor's microsecond clock for the relative timing of
/// firings; they differ in the offset.
enum class TimeSource : std::uint8_t {
  kSensor,    ///< sensor's "past the hour" + the hour of the pcap record: right for a GPS/PPS-synced sensor
  kRecorder,  ///< sensor clock shifted so the first packet matches its pcap record time: for a free-running
              ///< sensor clock (no GPS), so the points share the recorder's clock with the other sensors
};

struct Vlp16PcapOptions {
  Vlp16DecoderOptions decoder{};
  double cut_angle_deg = 0.0;  ///< sweeps start where the firing azimuth crosses this, [0, 360)
  std::uint16_t data_port =
      2368;  ///< UDP destination port of data packets; others (e.g. 8308 position) are skipped
  /// Packet-to-packet time jump above which packets count as lost: the sweep in progress ends incomplete.
  /// A packet spans 1.33 ms (0.66 ms dual), so 5 ms means about 3 lost packets or more.
  double max_gap_s = 0.005;
  /// false: packets on the data port that are not VLP-16 data (wrong size, other model, bad block flag,
  /// unknown mode or timestamp) or that go back in time are skipped, counted and logged once per kind.
  /// true: the first such packet throws perennial::InputError with the file and packet number.
  bool strict = false;
  TimeSource time_source = TimeSource::kSensor;
  /// kSensor only: a warning is logged when the first packet's time is farther than this from its record
  /// time.
  double clock_warning_s = 1.0;
  /// false: no points are made, only the sweeps' timing, returns and packet spans (an index of the file,
  /// see Vlp16PcapIndex): every check, counter and warning is the same, the geometry is skipped.
  bool make_points = true;
  /// true: the reader keeps a Vlp16PacketRef of every decoded data packet (packets()).
  bool record_packets = false;
};

struct Vlp16PcapStats {
  std::size_t records = 0;       ///< pcap records read
  std::size_t data_packets = 0;  ///< VLP-16 data packets decoded
  std::size_t non_udp = 0;       ///< records that are not IPv4/UDP
  std::size_t other_port = 0;    ///< UDP datagrams not for the data port (position packets, ...)
  std::size_t wrong_size = 0;
  std::size_t other_model = 0;
  /// The other_model packets by product id (factory byte; vlp16::model_name() names it).
  std::map<std::uint8_t, std::size_t> other_models;
  std::size_t malformed = 0;  ///< bad block flag, unknown return mode, timestamp past the hour, time jumping
                              ///< hours ahead of the previous packet's (a corrupt receive stamp)
  std::size_t time_backwards = 0;  ///< packets older than (or as old as) the previous one
  std::size_t gaps = 0;            ///< jumps over max_gap_s
  std::size_t returns = 0;  ///< in range and in view (points made of them: `points`, see laser_windows)
  std::size_t points = 0;
  std::size_t revolutions = 0;
  /// Data-port packets that were not decoded.
  [[nodiscard]] std::size_t skipped() const { return wrong_size + other_model + malformed + time_backwards; }
};

/// Absolute time of a packet [UNIX s]: its "microseconds past the hour" with the hour of the pcap record
/// time, choosing the hour that puts it nearest the record time (a packet stamped 59:59.9 may be
/// recorded at 00:00.1 of the next hour, and a sensor clock may run slightly ahead of the recorder's).
double vlp16_packet_time(std::uint32_t us_past_hour, double record_time_s);

/// What to do when the sensor clock is far from the receive times (kSensor only).
enum class SensorClockPolicy : std::uint8_t {
  kWarn,             ///< log it (a pcap: the user chooses TimeSource::kRecorder)
  kRecorderWhenOff,  ///< take the recorder's clock, with a warning (a ROS bag: its streams share that clock)
};

class Vlp16PacketStream {
 public:
  /// `source` names the input in messages (a file, "<bag>:/velodyne_packets"). Uses options.decoder,
  /// make_points, cut_angle_deg, max_gap_s, strict, time_source and clock_warning_s; packets come already
  /// selected (no ports).
  Vlp16PacketStream(std::string source, const Vlp16PcapOptions& options = {},
                    SensorClockPolicy clock = SensorClockPolicy::kRecorderWhenOff);

  /// One packet received at `receive_time_s`, `number` its 1-based number in the input (for messages);
  /// finished sweeps are appended to `done`. Returns the packet's time when it was decoded, nullopt when
  /// skipped. Throws perennial::InputError on a return-mode mismatch (or, strict, on any skip).
  std::optional<double> add(std::span<const std::uint8_t> payload, double receive_time_s, std::size_t number,
                            std::vector<LidarRevolution>& done);
  /// End of the input: the sweep in progress ends (incomplete).
  void finish(std::vector<LidarRevolution>& done);

  /// Counters of the packets given (records, non_udp and other_port are the carrier's to fill).
  [[nodiscard]] const Vlp16PcapStats& stats() const { return stats_; }
  /// Whether the points are on the recorder's clock (asked, or switched to).
  [[nodiscard]] bool recorder_clock() const { return recorder_clock_; }

 private:
  void skip(std::size_t& counter, unsigned kind, const std::string& what, std::size_t number);
  double packet_time(std::uint32_t us_past_hour, double receive_time_s);

  std::string source_;
  Vlp16PcapOptions options_;
  SensorClockPolicy clock_;
  Vlp16Decoder decoder_;
  RevolutionAssembler assembler_;
  Vlp16PcapStats stats_;
  std::vector<LidarPoint> points_;
  std::vector<SequenceStart> sequences_;
  std::optional<double> previous_time_;
  std::optional<double> jumped_receive_s_;  // receive time of a packet skipped for jumping hours ahead
  bool first_time_ = true;
  bool recorder_clock_ = false;     // kRecorder, asked or switched to
  double previous_sensor_s_ = 0.0;  // unwrapped sensor clock of the previous packet (recorder clock)
  double recorder_offset_s_ = 0.0;  // receive time - unwrapped sensor clock (recorder clock)
  unsigned warned_ = 0;             // bit per skip kind already logged
};

}  // namespace perennial::sensor
