#pragma once
// Velodyne position packets (VLP-16 User Manual rev. E, section 9.4): the 512-byte UDP payloads a sensor
// sends to port 8308 with its clock, the state of its PPS input and a copy of the last NMEA sentence it
// received from the GPS receiver wired to it ($GPRMC, or $GNRMC from a multi-constellation receiver).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace perennial::sensor {

namespace vlp16_position {
inline constexpr std::size_t kPacketSize = 512;
inline constexpr std::uint16_t kPort = 8308;
inline constexpr std::size_t kTimestampOffset = 198;  ///< uint32 LE, microseconds past the hour
inline constexpr std::size_t kPpsOffset = 202;        ///< PPS status byte
inline constexpr std::size_t kNmeaOffset = 206;       ///< ASCII sentence, NUL-padded
}  // namespace vlp16_position

/// The PPS status byte (offset 202): how the sensor's clock follows the PPS pulses of the GPS receiver.
enum class PpsStatus : std::uint8_t { kAbsent = 0, kSynchronizing = 1, kLocked = 2, kError = 3 };
/// "absent", "synchronizing", "locked", "error", or "unknown" for another byte.
const char* describe_pps(std::uint8_t status);

struct CalendarDate {
  int year = 0, month = 0, day = 0;
};

/// An NMEA RMC ("recommended minimum") sentence. Fields the receiver left empty (a receiver without a fix
/// sends "$GPRMC,,V,,,,,,,,,,N*53") are empty optionals.
struct RmcSentence {
  std::string talker;                            ///< "GP" (GPS), "GN" (several constellations), ...
  std::optional<double> utc_time_s;              ///< seconds past UTC midnight (hhmmss.ss)
  bool valid = false;                            ///< status A (a valid fix); V (void) otherwise
  std::optional<double> latitude_deg;            ///< north positive
  std::optional<double> longitude_deg;           ///< east positive
  std::optional<double> speed_mps;               ///< speed over ground (the sentence has knots)
  std::optional<double> course_deg;              ///< course over ground, clockwise from true north
  std::optional<CalendarDate> date;              ///< ddmmyy; a two-digit year yy is 20yy (19yy from 80 on)
  std::optional<double> magnetic_variation_deg;  ///< east positive
  char mode = 0;  ///< NMEA 2.3 mode: A autonomous, D differential, E estimated, N not valid, ...; 0 absent
  /// The date and time as UNIX seconds, when the sentence has both.
  [[nodiscard]] std::optional<double> unix_time() const;
};

/// Parses an RMC sentence ("$GPRMC,...*hh", trailing CR LF allowed) after checking its checksum. Returns
/// std::nullopt with the reason in `problem` (when given) for anything else: another sentence, a checksum
/// that does not match or is missing (a truncated sentence), too few fields, a field that is not a number
/// of its format.
std::optional<RmcSentence> parse_rmc(std::string_view sentence, std::string* problem = nullptr);

struct PositionPacket {
  std::size_t record = 0;          ///< 1-based pcap record number
  double record_time_s = 0.0;      ///< pcap capture time, UNIX seconds
  std::size_t payload_size = 0;    ///< 512 for a position packet; otherwise only `problem` is set
  std::uint32_t us_past_hour = 0;  ///< the sensor's clock, microseconds past the hour
  std::uint8_t pps = 0;            ///< PPS status byte (PpsStatus)
  std::string nmea;                ///< the sentence as in the packet, without its CR LF
  std::optional<RmcSentence> rmc;  ///< the parsed sentence
  std::string problem;             ///< why rmc is empty ("" when it is not)
};

/// Decodes one position packet payload. A payload that is not 512 bytes gets only `problem`.
PositionPacket decode_position_packet(std::span<const std::uint8_t> payload);

/// Every UDP datagram to `port` in a pcap (read with PcapUdpReader), decoded, in file order. Packets that
/// do not decode are kept with their `problem`. Throws perennial::InputError naming the file when it
/// cannot be read.
std::vector<PositionPacket> read_position_packets(const std::filesystem::path& file,
                                                  std::uint16_t port = vlp16_position::kPort);

}  // namespace perennial::sensor
