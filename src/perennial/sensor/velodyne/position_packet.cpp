#include "perennial/sensor/velodyne/position_packet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>

#include "perennial/sensor/velodyne/pcap_udp_reader.hpp"
#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {
namespace {

constexpr double kKnot_mps = 1852.0 / 3600.0;

bool all_digits(std::string_view s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// A whole field as a finite number (from_chars: no locale, no leading spaces or '+').
std::optional<double> number(std::string_view s) {
  double v = 0.0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

int two_digits(std::string_view s, std::size_t at) { return (s[at] - '0') * 10 + (s[at + 1] - '0'); }

// hhmmss or hhmmss.s...: seconds past midnight.
std::optional<double> utc_time(std::string_view s) {
  if (s.size() < 6 || !all_digits(s.substr(0, 6))) return std::nullopt;
  const int h = two_digits(s, 0), m = two_digits(s, 2);
  const std::optional<double> sec = number(s.substr(4));
  if (h > 23 || m > 59 || !sec || *sec >= 61.0) return std::nullopt;  // 60.x: a leap second
  return h * 3600.0 + m * 60.0 + *sec;
}

// (d)ddmm.mmm with its hemisphere letter: signed degrees. `degree_digits` is 2 for a latitude, 3 for a
// longitude; `negative` is the letter of the negative hemisphere (S, W).
std::optional<double> angle(std::string_view value, std::string_view hemisphere, std::size_t degree_digits,
                            double max_deg, char positive, char negative) {
  const std::size_t dot = std::min(value.find('.'), value.size());
  if (dot != degree_digits + 2 || !all_digits(value.substr(0, dot)) || hemisphere.size() != 1 ||
      (hemisphere[0] != positive && hemisphere[0] != negative))
    return std::nullopt;
  const std::optional<double> degrees = number(value.substr(0, degree_digits));
  const std::optional<double> minutes = number(value.substr(degree_digits));
  if (!degrees || !minutes || *minutes >= 60.0) return std::nullopt;
  const double a = *degrees + *minutes / 60.0;
  if (a > max_deg) return std::nullopt;
  return hemisphere[0] == negative ? -a : a;
}

std::optional<CalendarDate> date(std::string_view s) {
  if (s.size() != 6 || !all_digits(s)) return std::nullopt;
  const int d = two_digits(s, 0), m = two_digits(s, 2), yy = two_digits(s, 4);
  if (d < 1 || d > 31 || m < 1 || m > 12) return std::nullopt;
  return CalendarDate{yy < 80 ? 2000 + yy : 1900 + yy, m, d};
}

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
  std::vector<std::string_view> out;
  for (std::size_t from = 0;;) {
    const std::size_t to = s.find(sep, from);
    out.push_back(s.substr(from, to == std::string_view::npos ? std::string_view::npos : to - from));
    if (to == std::string_view::npos) return out;
    from = to + 1;
  }
}

std::optional<RmcSentence> fail(std::string* problem, std::string why) {
  if (problem != nullptr) *problem = std::move(why);
  return std::nullopt;
}

}  // namespace

const char* describe_pps(std::uint8_t status) {
  switch (static_cast<PpsStatus>(status)) {
    case PpsStatus::kAbsent:
      return "absent";
    case PpsStatus::kSynchronizing:
      return "synchronizing";
    case PpsStatus::kLocked:
      return "locked";
    case PpsStatus::kError:
      return "error";
  }
  return "unknown";
}

std::optional<double> RmcSentence::unix_time() const {
  if (!date || !utc_time_s) return std::nullopt;
  namespace c = std::chrono;
  const c::sys_days d{c::year{date->year} / c::month{static_cast<unsigned>(date->month)} /
                      c::day{static_cast<unsigned>(date->day)}};
  return static_cast<double>(d.time_since_epoch().count()) * 86400.0 + *utc_time_s;
}

std::optional<RmcSentence> parse_rmc(std::string_view s, std::string* problem) {
  while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == ' ')) s.remove_suffix(1);
  if (s.empty() || s[0] != '$') return fail(problem, "not an NMEA sentence (no leading '$')");
  const std::size_t star = s.rfind('*');
  if (star == std::string_view::npos) return fail(problem, "truncated sentence: no '*' checksum");
  if (s.size() != star + 3 || hex_digit(s[star + 1]) < 0 || hex_digit(s[star + 2]) < 0)
    return fail(problem, fmt::format("checksum '{}' is not two hex digits", s.substr(star + 1)));
  unsigned sum = 0;  // XOR of the characters between '$' and '*'
  for (std::size_t i = 1; i < star; ++i) sum ^= static_cast<unsigned char>(s[i]);
  const auto given = static_cast<unsigned>(hex_digit(s[star + 1]) * 16 + hex_digit(s[star + 2]));
  if (sum != given)
    return fail(
        problem,
        fmt::format("checksum mismatch: the sentence says {:02X}, its characters give {:02X}", given, sum));
  const std::vector<std::string_view> f = split(s.substr(1, star - 1), ',');
  if (f[0].size() != 5 || f[0].substr(2) != "RMC")
    return fail(problem, fmt::format("not an RMC sentence: ${}", f[0]));
  // time, status, latitude, N/S, longitude, E/W, speed, course, date: the fields every version has.
  if (f.size() < 10) return fail(problem, fmt::format("truncated RMC sentence: {} fields of 10", f.size()));
  RmcSentence r;
  r.talker = std::string(f[0].substr(0, 2));
  const auto bad = [&](const char* what, std::string_view field) {
    return fail(problem, fmt::format("bad {} field '{}'", what, field));
  };
  if (!f[1].empty() && !(r.utc_time_s = utc_time(f[1]))) return bad("time", f[1]);
  if (f[2] != "A" && f[2] != "V") return bad("status", f[2]);
  r.valid = f[2] == "A";
  if ((!f[3].empty() || !f[4].empty()) && !(r.latitude_deg = angle(f[3], f[4], 2, 90.0, 'N', 'S')))
    return bad("latitude", f[3]);
  if ((!f[5].empty() || !f[6].empty()) && !(r.longitude_deg = angle(f[5], f[6], 3, 180.0, 'E', 'W')))
    return bad("longitude", f[5]);
  if (r.valid && (!r.latitude_deg || !r.longitude_deg))
    return fail(problem, "status A (valid) without a position");
  if (!f[7].empty()) {
    const std::optional<double> knots = number(f[7]);
    if (!knots || *knots < 0.0) return bad("speed", f[7]);
    r.speed_mps = *knots * kKnot_mps;
  }
  if (!f[8].empty() && !(r.course_deg = number(f[8]))) return bad("course", f[8]);
  if (!f[9].empty() && !(r.date = date(f[9]))) return bad("date", f[9]);
  if (f.size() > 11 && !f[10].empty()) {
    const std::optional<double> v = number(f[10]);
    if (!v || (f[11] != "E" && f[11] != "W")) return bad("magnetic variation", f[10]);
    r.magnetic_variation_deg = f[11] == "W" ? -*v : *v;
  }
  if (f.size() > 12 && f[12].size() == 1) r.mode = f[12][0];
  return r;
}

PositionPacket decode_position_packet(std::span<const std::uint8_t> payload) {
  PositionPacket p;
  p.payload_size = payload.size();
  if (payload.size() != vlp16_position::kPacketSize) {
    p.problem = fmt::format("payload is {} bytes, not {} (not a position packet)", payload.size(),
                            vlp16_position::kPacketSize);
    return p;
  }
  p.us_past_hour = vlp16::read_u32(payload.data() + vlp16_position::kTimestampOffset);
  p.pps = payload[vlp16_position::kPpsOffset];
  const auto text = payload.subspan(vlp16_position::kNmeaOffset);
  const auto end = std::find(text.begin(), text.end(), std::uint8_t{0});
  p.nmea.assign(text.begin(), end);
  while (!p.nmea.empty() && (p.nmea.back() == '\r' || p.nmea.back() == '\n')) p.nmea.pop_back();
  if (p.nmea.empty())
    p.problem = "no NMEA sentence (the sensor has received none)";
  else
    p.rmc = parse_rmc(p.nmea, &p.problem);
  return p;
}

std::vector<PositionPacket> read_position_packets(const std::filesystem::path& file, std::uint16_t port) {
  PcapUdpReader reader(file);
  std::vector<PositionPacket> out;
  while (const std::optional<UdpDatagram> d = reader.next()) {
    if (d->dst_port != port) continue;
    PositionPacket p = decode_position_packet(d->payload);
    p.record = d->record;
    p.record_time_s = d->record_time_s;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace perennial::sensor
