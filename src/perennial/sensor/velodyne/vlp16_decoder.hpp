#pragma once
// Decodes VLP-16 data packets (1206-byte payloads) into points with per-firing time, following the
// VLP-16 User Manual (rev. E) sections 9.3 (packet format), 9.5 (firing timing) and 9.6 (azimuth
// interpolation) and the ROS velodyne_pointcloud geometry for per-laser offsets.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "perennial/sensor/velodyne/lidar_point.hpp"
#include "perennial/sensor/velodyne/vlp16_calibration.hpp"
#include "perennial/sensor/velodyne/vlp16_packet.hpp"

namespace perennial::sensor {

/// Which returns to keep. kAll takes whatever the packet holds; kDual requires dual-return packets;
/// kStrongest/kLast take that return from single or dual packets (a packet recorded in the other single
/// mode cannot give it and is reported as kReturnModeMismatch).
enum class ReturnSelection : std::uint8_t { kAll, kStrongest, kLast, kDual };

/// Distances [m] of one laser that become points; min_m > max_m: none (a beam that never reaches what the
/// consumer keeps, e.g. one pointing above the occupancy vector's height band).
struct LaserRangeWindow {
  double min_m = 0.0;
  double max_m = 1e9;
};

/// A window per laser and azimuth sector: the corrected firing azimuth (LidarPoint::azimuth, [0, 2 pi)) is
/// cut into `sectors` equal parts; windows[laser * sectors + sector].
struct LaserRangeWindows {
  int sectors = 1;
  std::vector<LaserRangeWindow> windows = std::vector<LaserRangeWindow>(16);
};

struct Vlp16DecoderOptions {
  Vlp16Calibration calibration = Vlp16Calibration::factory_default();
  ReturnSelection returns = ReturnSelection::kAll;
  double min_range_m = 0.3;  ///< shorter returns are dropped (noise in the sensor's window); nebula's default
  double max_range_m = 130.0;  ///< the VLP-16's rated range; farther returns are dropped
  /// Field of view kept, on the firing azimuth [deg]: points outside [min, max] are dropped; min > max
  /// keeps the wrap-around sector (e.g. 270..90 = the front half). Masks the car body behind the sensor.
  double azimuth_min_deg = 0.0;
  double azimuth_max_deg = 360.0;
  /// Per laser id and azimuth sector, a distance window on top of [min_range_m, max_range_m], checked on
  /// the raw distance before any geometry: a consumer that keeps only part of the scene (the occupancy
  /// vector's height band outside the car's body, see band_range_windows() in occupancy_vector_builder.hpp)
  /// skips the trigonometry, the copy and the storage of every other return. Returns outside it still count
  /// in the sweep's extent (LidarRevolution::returns and the first and last return times), so the sweep's
  /// timing is unchanged.
  std::optional<LaserRangeWindows> laser_windows;
};

enum class PacketStatus : std::uint8_t {
  kOk,
  kWrongSize,           ///< payload is not 1206 bytes
  kOtherModel,          ///< factory byte is not 0x22 (VLP-32C 0x28, HDL-32E 0x21, ...)
  kBadBlockFlag,        ///< a block does not start with 0xFF 0xEE
  kUnknownReturnMode,   ///< return-mode byte is not 0x37/0x38/0x39
  kReturnModeMismatch,  ///< the packet cannot give the requested returns
};
const char* describe(PacketStatus status);

/// Where each firing sequence starts in the decoded output (for cutting sweeps at an azimuth).
struct SequenceStart {
  std::uint32_t first_point = 0;  ///< index into the point vector
  float azimuth_rad = 0.0f;       ///< azimuth of the sequence's first firing, [0, 2 pi)
  double time = 0.0;              ///< absolute time of the sequence's first firing [s]
  /// Returns of the sequence inside the range limits and the field of view, with or without a point (the
  /// laser windows drop points, not returns), and the times of the first and the last of them [s].
  std::uint32_t returns = 0;
  double first_return_time = 0.0;
  double last_return_time = 0.0;
};

class Vlp16Decoder {
 public:
  explicit Vlp16Decoder(const Vlp16DecoderOptions& options = {});

  [[nodiscard]] PacketStatus check(std::span<const std::uint8_t> payload) const;
  /// Appends the points of a packet that passed check(); packet_time_s is the absolute time of its first
  /// firing. Points come in firing order, a sequence's points contiguous (also across the two blocks of a
  /// dual-return pair). When both dual returns are equal, one point is emitted (kLastAndStrongest).
  void decode(std::span<const std::uint8_t> payload, double packet_time_s, std::vector<LidarPoint>& points,
              std::vector<SequenceStart>* sequences = nullptr) const;
  /// Microseconds past the top of the hour stamped in the packet.
  static std::uint32_t packet_us_past_hour(std::span<const std::uint8_t> payload);
  static ReturnMode packet_return_mode(std::span<const std::uint8_t> payload);
  /// Time covered by one packet's firing sequences [s]: 24 sequences single, 12 dual.
  static double packet_duration_s(ReturnMode mode);

  [[nodiscard]] const Vlp16DecoderOptions& options() const { return options_; }

 private:
  struct Laser {
    double cos_el, sin_el, rot_rad, dist_m, vert_offset_m, horiz_offset_m;
    std::uint8_t ring;
    float elevation_rad;
    // Raw distances (counts) that are returns -- inside the range limits -- and those that become
    // points -- inside the laser's window too -- as [first, first + span] (first = UINT32_MAX: none).
    std::uint32_t return_first, return_span, point_first, point_span;  // point_*: all sectors together
  };
  struct RawWindow {
    std::uint32_t first, span;
  };
  /// A firing's corrected azimuth with its cosine and sine (computed once for both returns).
  struct Azimuth {
    double rad, cos, sin;
  };
  void emit(const std::uint8_t* channel, double distance, const Laser& laser, std::uint8_t laser_id,
            const Azimuth& azimuth, double time, ReturnType type, std::vector<LidarPoint>& points) const;
  /// The raw counts r >= 1 whose distance r * resolution + correction lies in [min_m, max_m].
  [[nodiscard]] std::pair<std::uint32_t, std::uint32_t> raw_interval(double min_m, double max_m,
                                                                     double correction_m) const;

  [[nodiscard]] bool in_view(double azimuth_rad) const;

  Vlp16DecoderOptions options_;
  std::array<Laser, 16> lasers_{};
  int sectors_ = 0;  // of the laser windows; 0: none (one window per laser, in Laser)
  double sector_per_rad_ = 0.0;
  std::vector<RawWindow> sector_windows_;  // [laser * sectors_ + sector]
  double view_min_rad_ = 0.0, view_max_rad_ = 0.0;
  bool full_view_ = true;
};

}  // namespace perennial::sensor
