#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

#include <cmath>
#include <numbers>

#include "perennial/core/error.hpp"

namespace perennial::sensor {
namespace {

constexpr double kCentiDegToRad = std::numbers::pi / 18000.0;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kBlockDuration_s = 2.0 * vlp16::kSequencePeriod_s;  // two sequences per block (pair)

double wrap_2pi(double a) {
  if (a >= 0.0 && a < kTwoPi) return a;  // the usual case, without a division
  a = std::fmod(a, kTwoPi);
  return a < 0.0 ? a + kTwoPi : a;
}

std::uint16_t block_azimuth(const std::uint8_t* payload, int block) {
  return vlp16::read_u16(payload + static_cast<std::size_t>(block) * vlp16::kBlockSize + 2);
}

}  // namespace

const char* describe(PacketStatus status) {
  switch (status) {
    case PacketStatus::kOk: return "ok";
    case PacketStatus::kWrongSize: return "payload is not 1206 bytes";
    case PacketStatus::kOtherModel: return "not a VLP-16 (factory byte is not 0x22)";
    case PacketStatus::kBadBlockFlag: return "a data block does not start with 0xFFEE";
    case PacketStatus::kUnknownReturnMode: return "unknown return-mode byte";
    case PacketStatus::kReturnModeMismatch: return "recorded in a return mode that cannot give the requested returns";
  }
  return "?";
}

Vlp16Decoder::Vlp16Decoder(const Vlp16DecoderOptions& options) : options_(options) {
  if (!(options.min_range_m >= 0.0) || !(options.max_range_m > options.min_range_m))
    throw OptionsError("VLP-16 decoder: need 0 <= min_range_m < max_range_m");
  if (!(options.azimuth_min_deg >= 0.0 && options.azimuth_min_deg <= 360.0 && options.azimuth_max_deg >= 0.0 &&
        options.azimuth_max_deg <= 360.0))
    throw OptionsError("VLP-16 decoder: azimuth window limits must be in [0, 360] deg");
  full_view_ = options.azimuth_min_deg == 0.0 && options.azimuth_max_deg == 360.0;
  view_min_rad_ = options.azimuth_min_deg * std::numbers::pi / 180.0;
  view_max_rad_ = options.azimuth_max_deg * std::numbers::pi / 180.0;
  const auto rings = options.calibration.rings();
  for (std::size_t i = 0; i < lasers_.size(); ++i) {
    const LaserCorrection& c = options.calibration.lasers[i];
    lasers_[i] = {std::cos(c.vert_correction_rad), std::sin(c.vert_correction_rad), c.rot_correction_rad,
                  c.dist_correction_m, c.vert_offset_m, c.horiz_offset_m, rings[i],
                  static_cast<float>(c.vert_correction_rad)};
  }
}

PacketStatus Vlp16Decoder::check(std::span<const std::uint8_t> payload) const {
  if (payload.size() != vlp16::kPacketSize) return PacketStatus::kWrongSize;
  if (payload[vlp16::kFactoryOffset] != vlp16::kFactoryVlp16) return PacketStatus::kOtherModel;
  for (int b = 0; b < vlp16::kBlocks; ++b)
    if (vlp16::read_u16(payload.data() + static_cast<std::size_t>(b) * vlp16::kBlockSize) != vlp16::kBlockFlag)
      return PacketStatus::kBadBlockFlag;
  const std::uint8_t mode = payload[vlp16::kReturnModeOffset];
  if (mode != 0x37 && mode != 0x38 && mode != 0x39) return PacketStatus::kUnknownReturnMode;
  const auto m = static_cast<ReturnMode>(mode);
  const ReturnSelection sel = options_.returns;
  const bool ok = sel == ReturnSelection::kAll || m == ReturnMode::kDual ||
                  (sel == ReturnSelection::kStrongest && m == ReturnMode::kStrongest) ||
                  (sel == ReturnSelection::kLast && m == ReturnMode::kLast);
  return ok ? PacketStatus::kOk : PacketStatus::kReturnModeMismatch;
}

std::uint32_t Vlp16Decoder::packet_us_past_hour(std::span<const std::uint8_t> payload) {
  return vlp16::read_u32(payload.data() + vlp16::kTimestampOffset);
}

ReturnMode Vlp16Decoder::packet_return_mode(std::span<const std::uint8_t> payload) {
  return static_cast<ReturnMode>(payload[vlp16::kReturnModeOffset]);
}

double Vlp16Decoder::packet_duration_s(ReturnMode mode) {
  const int groups = mode == ReturnMode::kDual ? vlp16::kBlocks / 2 : vlp16::kBlocks;
  return groups * kBlockDuration_s;
}

bool Vlp16Decoder::in_view(double azimuth_rad) const {
  if (full_view_) return true;
  const double a = wrap_2pi(azimuth_rad);
  return view_min_rad_ <= view_max_rad_ ? (a >= view_min_rad_ && a <= view_max_rad_)
                                        : (a >= view_min_rad_ || a <= view_max_rad_);
}

void Vlp16Decoder::emit(const std::uint8_t* channel, const Laser& laser, std::uint8_t laser_id, const Azimuth& azimuth,
                        double time, ReturnType type, std::vector<LidarPoint>& points) const {
  const std::uint16_t raw = vlp16::read_u16(channel);
  if (raw == 0) return;  // no return
  const double d = raw * options_.calibration.distance_resolution_m + laser.dist_m;
  if (d < options_.min_range_m || d > options_.max_range_m) return;
  const double az = azimuth.rad, c = azimuth.cos, s = azimuth.sin;
  // velodyne_pointcloud geometry (manual frame: x right, y forward), turned into x forward, y left.
  const double xy = d * laser.cos_el - laser.vert_offset_m * laser.sin_el;
  LidarPoint p;
  p.x = static_cast<float>(xy * c + laser.horiz_offset_m * s);
  p.y = static_cast<float>(-xy * s + laser.horiz_offset_m * c);
  p.z = static_cast<float>(d * laser.sin_el + laser.vert_offset_m * laser.cos_el);
  p.distance = static_cast<float>(d);
  p.azimuth = static_cast<float>(az);
  p.elevation = laser.elevation_rad;
  p.time = time;
  p.intensity = channel[2];
  p.laser_id = laser_id;
  p.ring = laser.ring;
  p.return_type = type;
  points.push_back(p);
}

void Vlp16Decoder::decode(std::span<const std::uint8_t> payload, double packet_time_s, std::vector<LidarPoint>& points,
                          std::vector<SequenceStart>* sequences) const {
  const std::uint8_t* data = payload.data();
  const ReturnMode mode = packet_return_mode(payload);
  const bool dual = mode == ReturnMode::kDual;
  const int stride = dual ? 2 : 1;  // dual: blocks (2g, 2g+1) = (last, strongest) of the same firings
  const int groups = vlp16::kBlocks / stride;
  const ReturnSelection sel = options_.returns;
  const bool want_last = sel != ReturnSelection::kStrongest;
  const bool want_strongest = sel != ReturnSelection::kLast;
  const ReturnType single_type = mode == ReturnMode::kLast ? ReturnType::kLast : ReturnType::kStrongest;

  double delta = 0.0;  // azimuth advance over one group [centi-deg]; the last group reuses the previous one
  for (int g = 0; g < groups; ++g) {
    const std::uint8_t* block = data + static_cast<std::size_t>(g * stride) * vlp16::kBlockSize;
    const double azimuth = block_azimuth(data, g * stride);
    if (g + 1 < groups) {
      delta = std::fmod(block_azimuth(data, (g + 1) * stride) - azimuth + 36000.0, 36000.0);
      if (delta > 18000.0) delta = 0.0;  // not a forward step: a stopped head or a corrupt azimuth
    }
    const double group_time = packet_time_s + g * kBlockDuration_s;
    // One sine and cosine per group; each firing's azimuth is a small step from it (angle addition with a
    // series for the step: exact to 1e-13 for the sub-degree steps of one block and any laser correction
    // under 0.05 rad, else computed directly).
    const double group_rad = azimuth * kCentiDegToRad;
    const double cg = std::cos(group_rad), sg = std::sin(group_rad);
    const auto firing_azimuth = [&](double az_rad, const Laser& laser) {
      const double a = az_rad - laser.rot_rad;
      const double step = a - group_rad;
      Azimuth r{wrap_2pi(a), 0.0, 0.0};
      if (std::abs(step) < 0.05) {
        const double s2 = step * step;
        const double cd = 1.0 - s2 / 2.0 + s2 * s2 / 24.0 - s2 * s2 * s2 / 720.0;
        const double sd = step * (1.0 - s2 / 6.0 + s2 * s2 / 120.0 - s2 * s2 * s2 / 5040.0);
        r.cos = cg * cd - sg * sd;
        r.sin = sg * cd + cg * sd;
      } else {
        r.cos = std::cos(a);
        r.sin = std::sin(a);
      }
      return r;
    };
    for (int seq = 0; seq < vlp16::kSequencesPerBlock; ++seq) {
      const double seq_offset = seq * vlp16::kSequencePeriod_s;
      if (sequences != nullptr)
        sequences->push_back({static_cast<std::uint32_t>(points.size()),
                              static_cast<float>(wrap_2pi((azimuth + delta * seq_offset / kBlockDuration_s) * kCentiDegToRad)),
                              group_time + seq_offset});
      for (int l = 0; l < vlp16::kLasers; ++l) {
        const double offset = vlp16::firing_offset_s(seq, l);
        // Manual 9.6: the head turns during the firings, so each firing gets its own azimuth.
        const double az_rad = (azimuth + delta * offset / kBlockDuration_s) * kCentiDegToRad;
        const double time = group_time + offset;
        const auto channel_offset = static_cast<std::size_t>(4 + 3 * (seq * vlp16::kLasers + l));
        if (!in_view(az_rad)) continue;
        const auto id = static_cast<std::uint8_t>(l);
        const Azimuth fa = firing_azimuth(az_rad, lasers_[l]);
        if (!dual) {
          emit(block + channel_offset, lasers_[l], id, fa, time, single_type, points);
          continue;
        }
        const std::uint8_t* last = block + channel_offset;
        const std::uint8_t* strongest = block + vlp16::kBlockSize + channel_offset;
        const bool same = last[0] == strongest[0] && last[1] == strongest[1];
        if (want_last) emit(last, lasers_[l], id, fa, time, same ? ReturnType::kLastAndStrongest : ReturnType::kLast, points);
        if (want_strongest && !(same && want_last))
          emit(strongest, lasers_[l], id, fa, time, same ? ReturnType::kLastAndStrongest : ReturnType::kStrongest,
               points);
      }
    }
  }
}

}  // namespace perennial::sensor
