#pragma once
// Reads a VLP-16 recording (pcap) sweep by sweep: UDP datagrams -> checked data packets -> points with
// absolute time -> revolutions. Odd packets are skipped and counted (or rejected in strict mode).
#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/pcap_udp_reader.hpp"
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

/// A decoded data packet: where to read it again and the absolute time the reader gave it.
struct Vlp16PacketRef {
  std::uint64_t payload_offset = UdpDatagram::kNoOffset;  ///< in the file (classic pcap only)
  std::size_t record = 0;                                 ///< 1-based pcap record number
  double time = 0.0;                                      ///< of the packet's first firing [s]
  std::uint32_t us_past_hour = 0;                         ///< the packet's own timestamp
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
  std::size_t malformed = 0;       ///< bad block flag, unknown return mode, timestamp past the hour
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

class Vlp16PcapReader {
 public:
  /// Throws perennial::InputError naming the file when it cannot be opened.
  Vlp16PcapReader(const std::filesystem::path& file, const Vlp16PcapOptions& options = {});

  /// The next revolution (complete or not), std::nullopt at the end. Throws perennial::InputError with file
  /// and packet number on a cut record, a return-mode mismatch, or (strict) any skipped packet; and, at the
  /// end, naming the file and what it holds instead, when it held no VLP-16 data packet at all (e.g. the
  /// packets of another Velodyne model, see no_vlp16_data_message()).
  std::optional<LidarRevolution> next();
  [[nodiscard]] const Vlp16PcapStats& stats() const { return stats_; }
  /// The decoded data packets so far, in order (LidarRevolution::packets indexes them); empty unless
  /// Vlp16PcapOptions::record_packets.
  [[nodiscard]] const std::vector<Vlp16PacketRef>& packets() const { return packets_; }

 private:
  bool read_packet();  // false at end of file
  void skip(std::size_t& counter, unsigned kind, const std::string& what, const UdpDatagram& d);

  std::filesystem::path file_;
  Vlp16PcapOptions options_;
  PcapUdpReader udp_;
  Vlp16Decoder decoder_;
  RevolutionAssembler assembler_;
  Vlp16PcapStats stats_;
  std::vector<LidarPoint> points_;
  std::vector<SequenceStart> sequences_;
  std::vector<LidarRevolution> ready_;
  std::vector<Vlp16PacketRef> packets_;
  std::size_t ready_next_ = 0;
  [[nodiscard]] double packet_time(std::uint32_t us_past_hour, double record_time_s);

  std::optional<double> previous_time_;
  std::optional<double> previous_sensor_s_;  // unwrapped sensor clock of the previous packet (kRecorder)
  double recorder_offset_s_ = 0.0;           // recorder time - unwrapped sensor clock (kRecorder)
  bool finished_ = false;
  unsigned warned_ = 0;  // bit per skip kind already logged
};

/// Why a recording that gave no VLP-16 data packet is unusable, in one line naming the file: "<file>: 1200
/// data packets of a Velodyne HDL-32E (factory byte 0x21): perennial decodes VLP-16 packets only", or the
/// datagrams on the data port that were not VLP-16 data, or that there were none.
std::string no_vlp16_data_message(const std::filesystem::path& file, const Vlp16PcapStats& stats,
                                  std::uint16_t data_port);

/// Reads a whole recording into memory (small files, tests); `stats` receives the counters when given.
std::vector<LidarRevolution> read_vlp16_pcap(const std::filesystem::path& file,
                                             const Vlp16PcapOptions& options = {},
                                             Vlp16PcapStats* stats = nullptr);

}  // namespace perennial::sensor
