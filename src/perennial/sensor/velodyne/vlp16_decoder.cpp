#include "perennial/sensor/velodyne/vlp16_decoder.hpp"

#include <algorithm>
#include <bit>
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

// A raw count's distance [m]: one function for the decoder and its count intervals, so both agree.
inline double raw_distance(std::uint32_t raw, double resolution_m, double correction_m) {
  return static_cast<double>(raw) * resolution_m + correction_m;
}

std::uint16_t block_azimuth(const std::uint8_t* payload, int block) {
  return vlp16::read_u16(payload + static_cast<std::size_t>(block) * vlp16::kBlockSize + 2);
}

}  // namespace

const char* describe(PacketStatus status) {
  switch (status) {
    case PacketStatus::kOk:
      return "ok";
    case PacketStatus::kWrongSize:
      return "payload is not 1206 bytes";
    case PacketStatus::kOtherModel:
      return "not a VLP-16 (factory byte is not 0x22)";
    case PacketStatus::kBadBlockFlag:
      return "a data block does not start with 0xFFEE";
    case PacketStatus::kUnknownReturnMode:
      return "unknown return-mode byte";
    case PacketStatus::kReturnModeMismatch:
      return "recorded in a return mode that cannot give the requested returns";
  }
  return "?";
}

Vlp16Decoder::Vlp16Decoder(const Vlp16DecoderOptions& options) : options_(options) {
  if (!(options.min_range_m >= 0.0) || !(options.max_range_m > options.min_range_m))
    throw OptionsError("VLP-16 decoder: need 0 <= min_range_m < max_range_m");
  if (!(options.azimuth_min_deg >= 0.0 && options.azimuth_min_deg <= 360.0 &&
        options.azimuth_max_deg >= 0.0 && options.azimuth_max_deg <= 360.0))
    throw OptionsError("VLP-16 decoder: azimuth window limits must be in [0, 360] deg");
  full_view_ = options.azimuth_min_deg == 0.0 && options.azimuth_max_deg == 360.0;
  view_min_rad_ = options.azimuth_min_deg * std::numbers::pi / 180.0;
  view_max_rad_ = options.azimuth_max_deg * std::numbers::pi / 180.0;
  const auto rings = options.calibration.rings();
  if (options.laser_windows) {
    const LaserRangeWindows& w = *options.laser_windows;
    if (w.sectors < 1 || w.windows.size() != 16 * static_cast<std::size_t>(w.sectors))
      throw OptionsError("VLP-16 decoder: laser windows need sectors >= 1 and 16 x sectors windows");
    for (const LaserRangeWindow& x : w.windows)
      if (std::isnan(x.min_m) || std::isnan(x.max_m))
        throw OptionsError("VLP-16 decoder: a laser window is NaN");
    if (w.sectors > 1) {
      sectors_ = w.sectors;
      sector_per_rad_ = w.sectors / kTwoPi;
    }
  }
  for (std::size_t i = 0; i < lasers_.size(); ++i) {
    const LaserCorrection& c = options.calibration.lasers[i];
    // One window per laser: the laser's own, or the hull of its sectors' (the quick test of decode()).
    double min_m = options.min_range_m, max_m = options.max_range_m;
    if (options.laser_windows) {
      const LaserRangeWindows& w = *options.laser_windows;
      double lo = 1e300, hi = -1e300;
      for (int k = 0; k < w.sectors; ++k) {
        const LaserRangeWindow& x =
            w.windows[i * static_cast<std::size_t>(w.sectors) + static_cast<std::size_t>(k)];
        const double a = std::max(x.min_m, options.min_range_m), b = std::min(x.max_m, options.max_range_m);
        if (sectors_ > 0) {
          const auto r = raw_interval(a, b, c.dist_correction_m);  // none when a > b
          sector_windows_.push_back({r.first, r.second});
        }
        if (a > b) continue;  // nothing in this sector
        lo = std::min(lo, a);
        hi = std::max(hi, b);
      }
      min_m = lo;  // lo > hi: no sector keeps anything
      max_m = hi;
    }
    const auto returns = raw_interval(options.min_range_m, options.max_range_m, c.dist_correction_m);
    const auto points = raw_interval(min_m, max_m, c.dist_correction_m);
    lasers_[i] = {std::cos(c.vert_correction_rad),
                  std::sin(c.vert_correction_rad),
                  c.rot_correction_rad,
                  c.dist_correction_m,
                  c.vert_offset_m,
                  c.horiz_offset_m,
                  rings[i],
                  static_cast<float>(c.vert_correction_rad),
                  returns.first,
                  returns.second,
                  points.first,
                  points.second};
  }
}

std::pair<std::uint32_t, std::uint32_t> Vlp16Decoder::raw_interval(double min_m, double max_m,
                                                                   double correction_m) const {
  // No count passes raw - first <= span with first = UINT32_MAX and span 0 (raw + 1 is never 0).
  constexpr std::pair<std::uint32_t, std::uint32_t> kNone{0xFFFFFFFFu, 0u};
  constexpr std::int64_t kMaxRaw = 0xFFFF;
  const double res = options_.calibration.distance_resolution_m;
  if (!(res > 0.0) || !(min_m <= max_m)) return kNone;
  // The same expression as decode() so the integer test decides exactly as the metric one: distance is
  // increasing in the count, so the counts inside are one run; the estimate is then walked to its edges.
  const auto distance = [&](std::int64_t r) {
    return raw_distance(static_cast<std::uint32_t>(r), res, correction_m);
  };
  const auto clamp = [](double r) { return static_cast<std::int64_t>(std::clamp(r, 0.0, 70000.0)); };
  std::int64_t first = clamp(std::ceil((min_m - correction_m) / res));
  while (first > 1 && distance(first - 1) >= min_m) --first;
  first = std::max<std::int64_t>(first, 1);  // 0 is "no return", whatever the correction
  while (first <= kMaxRaw && distance(first) < min_m) ++first;
  std::int64_t last = clamp(std::floor((max_m - correction_m) / res));
  while (last < kMaxRaw && distance(last + 1) <= max_m) ++last;
  last = std::min(last, kMaxRaw);
  while (last >= first && distance(last) > max_m) --last;
  if (first > last) return kNone;
  return {static_cast<std::uint32_t>(first), static_cast<std::uint32_t>(last - first)};
}

PacketStatus Vlp16Decoder::check(std::span<const std::uint8_t> payload) const {
  if (payload.size() != vlp16::kPacketSize) return PacketStatus::kWrongSize;
  if (payload[vlp16::kFactoryOffset] != vlp16::kFactoryVlp16) return PacketStatus::kOtherModel;
  for (int b = 0; b < vlp16::kBlocks; ++b)
    if (vlp16::read_u16(payload.data() + static_cast<std::size_t>(b) * vlp16::kBlockSize) !=
        vlp16::kBlockFlag)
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

void Vlp16Decoder::emit(const std::uint8_t* channel, double distance, const Laser& laser,
                        std::uint8_t laser_id, const Azimuth& azimuth, double time, ReturnType type,
                        std::vector<LidarPoint>& points) const {
  const double d = distance, az = azimuth.rad, c = azimuth.cos, s = azimuth.sin;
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

void Vlp16Decoder::decode(std::span<const std::uint8_t> payload, double packet_time_s,
                          std::vector<LidarPoint>& points, std::vector<SequenceStart>* sequences) const {
  const std::uint8_t* data = payload.data();
  const ReturnMode mode = packet_return_mode(payload);
  const bool dual = mode == ReturnMode::kDual;
  const int stride = dual ? 2 : 1;  // dual: blocks (2g, 2g+1) = (last, strongest) of the same firings
  const int groups = vlp16::kBlocks / stride;
  const ReturnSelection sel = options_.returns;
  const bool want_last = sel != ReturnSelection::kStrongest;
  const bool want_strongest = sel != ReturnSelection::kLast;
  const ReturnType single_type = mode == ReturnMode::kLast ? ReturnType::kLast : ReturnType::kStrongest;
  const double resolution = options_.calibration.distance_resolution_m;
  SequenceStart unused;  // receives the extent when the caller wants no sequences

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
    // (Computed at the group's first point only: a group without one -- the sky, or a reader that makes
    // no points -- needs no trigonometry.)
    const double group_rad = azimuth * kCentiDegToRad;
    double cg = 0.0, sg = 0.0;
    bool have_group_trig = false;
    const auto firing_azimuth = [&](double az_rad, const Laser& laser) {
      const double a = az_rad - laser.rot_rad;
      const double step = a - group_rad;
      Azimuth r{wrap_2pi(a), 0.0, 0.0};
      if (std::abs(step) < 0.05) {
        if (!have_group_trig) {
          cg = std::cos(group_rad);
          sg = std::sin(group_rad);
          have_group_trig = true;
        }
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
      SequenceStart* extent = &unused;
      if (sequences != nullptr) {
        sequences->push_back(
            {static_cast<std::uint32_t>(points.size()),
             static_cast<float>(wrap_2pi((azimuth + delta * seq_offset / kBlockDuration_s) * kCentiDegToRad)),
             group_time + seq_offset});
        extent = &sequences->back();
      }
      // The returns are counted (and the first and last laser with one kept) for the sweep's extent; the
      // times are formed at the end of the sequence as for a point, so they are the same numbers.
      std::uint32_t returns = 0;
      int first_laser = -1, last_laser = -1;
      if (!dual && full_view_) {
        // The common case, single return over the whole turn: two bit masks of the 16 lasers (a return;
        // a return in the laser's window) from branch-free integer tests, then only the window's lasers.
        const std::uint8_t* channels = block + 4 + static_cast<std::size_t>(3 * seq * vlp16::kLasers);
        std::uint32_t return_mask = 0, point_mask = 0;
        for (int l = 0; l < vlp16::kLasers; ++l) {
          const std::uint32_t raw = vlp16::read_u16(channels + 3 * l);
          const Laser& laser = lasers_[l];
          return_mask |= static_cast<std::uint32_t>(raw - laser.return_first <= laser.return_span) << l;
          point_mask |= static_cast<std::uint32_t>(raw - laser.point_first <= laser.point_span) << l;
        }
        point_mask &= return_mask;  // (a window is inside the range limits; this keeps it so regardless)
        for (std::uint32_t m = point_mask; m != 0; m &= m - 1) {
          const int l = std::countr_zero(m);
          const std::uint8_t* channel = channels + 3 * l;
          const std::uint32_t raw = vlp16::read_u16(channel);
          const Laser& laser = lasers_[l];
          const double offset = vlp16::firing_offset_s(seq, l);
          const Azimuth fa =
              firing_azimuth((azimuth + delta * offset / kBlockDuration_s) * kCentiDegToRad, laser);
          if (sectors_ > 0) {
            const auto k = std::min(static_cast<int>(fa.rad * sector_per_rad_), sectors_ - 1);
            const RawWindow& w = sector_windows_[static_cast<std::size_t>(l * sectors_ + k)];
            if (raw - w.first > w.span) continue;
          }
          emit(channel, raw_distance(raw, resolution, laser.dist_m), laser, static_cast<std::uint8_t>(l), fa,
               group_time + offset, single_type, points);
        }
        if (return_mask != 0) {
          extent->returns = static_cast<std::uint32_t>(std::popcount(return_mask));
          extent->first_return_time = group_time + vlp16::firing_offset_s(seq, std::countr_zero(return_mask));
          extent->last_return_time =
              group_time + vlp16::firing_offset_s(seq, 31 - std::countl_zero(return_mask));
        }
        continue;
      }
      for (int l = 0; l < vlp16::kLasers; ++l) {
        const auto channel_offset = static_cast<std::size_t>(4 + 3 * (seq * vlp16::kLasers + l));
        // Single: the only return. Dual: the last, and the strongest in the next block.
        const std::uint8_t* first = block + channel_offset;
        const std::uint8_t* second = dual ? first + vlp16::kBlockSize : nullptr;
        const std::uint32_t raw_first = vlp16::read_u16(first);
        const std::uint32_t raw_second = dual ? vlp16::read_u16(second) : 0;
        const Laser& laser = lasers_[l];
        // Unsigned: a count under `first` wraps far above the span. Most firings (the sky, the ground
        // outside the band) end at these two integer tests, without any floating point.
        const bool return_first = raw_first - laser.return_first <= laser.return_span;
        const bool return_second = dual && raw_second - laser.return_first <= laser.return_span;
        if (!return_first && !return_second) continue;
        const double offset = vlp16::firing_offset_s(seq, l);
        // Manual 9.6: the head turns during the firings, so each firing gets its own azimuth.
        const auto firing_rad = [&] {
          return (azimuth + delta * offset / kBlockDuration_s) * kCentiDegToRad;
        };
        if (!full_view_ && !in_view(firing_rad())) continue;
        const auto id = static_cast<std::uint8_t>(l);
        Azimuth fa{};
        bool have_azimuth = false;  // the trigonometry only for a return that becomes a point
        bool counted = false;
        const auto take = [&](const std::uint8_t* channel, std::uint32_t raw, bool is_return,
                              ReturnType type) {
          if (!is_return) return;
          ++returns;
          counted = true;
          if (raw - laser.point_first > laser.point_span) return;  // outside the laser's window
          if (!have_azimuth) {
            fa = firing_azimuth(firing_rad(), laser);
            have_azimuth = true;
          }
          if (sectors_ > 0) {  // the window of the azimuth sector (the car body is in some only)
            const auto k = std::min(static_cast<int>(fa.rad * sector_per_rad_), sectors_ - 1);
            const RawWindow& w = sector_windows_[static_cast<std::size_t>(l * sectors_ + k)];
            if (raw - w.first > w.span) return;
          }
          emit(channel, raw_distance(raw, resolution, laser.dist_m), laser, id, fa, group_time + offset, type,
               points);
        };
        if (!dual) {
          take(first, raw_first, return_first, single_type);
        } else {
          const bool same = first[0] == second[0] && first[1] == second[1];
          if (want_last)
            take(first, raw_first, return_first, same ? ReturnType::kLastAndStrongest : ReturnType::kLast);
          if (want_strongest && !(same && want_last))
            take(second, raw_second, return_second,
                 same ? ReturnType::kLastAndStrongest : ReturnType::kStrongest);
        }
        if (counted) {
          if (first_laser < 0) first_laser = l;
          last_laser = l;
        }
      }
      if (returns > 0) {
        extent->returns = returns;
        extent->first_return_time = group_time + vlp16::firing_offset_s(seq, first_laser);
        extent->last_return_time = group_time + vlp16::firing_offset_s(seq, last_laser);
      }
    }
  }
}

}  // namespace perennial::sensor
