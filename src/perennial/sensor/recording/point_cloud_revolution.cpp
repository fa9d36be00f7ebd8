#include "perennial/sensor/recording/point_cloud_revolution.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <numbers>
#include <optional>
#include <string_view>
#include <vector>

#include "perennial/core/error.hpp"

namespace perennial::sensor::recording {
namespace {

constexpr double kRelativeLimit_s = 10.0;  // offsets from the stamp up to this (a sweep lasts < 1 s)
constexpr double kAbsoluteLimit_s = 60.0;  // absolute times this near the stamp
constexpr double kMaxSweep_s = 10.0;       // a time field spanning more is not one sweep's
constexpr double kTwoPi = 2.0 * std::numbers::pi;

std::size_t type_size(std::uint8_t type) {
  switch (type) {
    case PointField::kInt8:
    case PointField::kUint8:
      return 1;
    case PointField::kInt16:
    case PointField::kUint16:
      return 2;
    case PointField::kInt32:
    case PointField::kUint32:
    case PointField::kFloat32:
      return 4;
    case PointField::kFloat64:
      return 8;
    default:
      return 0;
  }
}

const char* type_name(std::uint8_t type) {
  static constexpr const char* kNames[] = {"?",     "int8",   "uint8",   "int16",  "uint16",
                                           "int32", "uint32", "float32", "float64"};
  return type < std::size(kNames) ? kNames[type] : "?";
}

bool is_float(std::uint8_t type) { return type == PointField::kFloat32 || type == PointField::kFloat64; }

// A field to read: where it is in a point, its type, and whether its bytes are swapped on this host.
struct Field {
  std::string_view name;
  std::uint32_t offset = 0;
  std::uint8_t type = 0;
  bool swap = false;

  // memcpy: fields need not be aligned (the Velodyne driver packs "time" at offset 18).
  [[nodiscard]] double read(const std::uint8_t* point) const {
    std::uint8_t b[8];
    const std::size_t n = type_size(type);
    std::memcpy(b, point + offset, n);
    if (swap) std::reverse(b, b + n);
    const auto as = [&b]<typename T>(T) {
      T v;
      std::memcpy(&v, b, sizeof v);
      return static_cast<double>(v);
    };
    switch (type) {
      case PointField::kInt8:
        return as(std::int8_t{});
      case PointField::kUint8:
        return as(std::uint8_t{});
      case PointField::kInt16:
        return as(std::int16_t{});
      case PointField::kUint16:
        return as(std::uint16_t{});
      case PointField::kInt32:
        return as(std::int32_t{});
      case PointField::kUint32:
        return as(std::uint32_t{});
      case PointField::kFloat32:
        return as(float{});
      default:
        return as(double{});
    }
  }
};

class CloudReader {
 public:
  explicit CloudReader(const PointCloud2& cloud)
      : cloud_(cloud), swap_(cloud.is_bigendian != (std::endian::native == std::endian::big)) {}

  [[nodiscard]] std::string where() const {
    return fmt::format("sensor_msgs/PointCloud2 at {:.6f} (frame '{}')", cloud_.header.stamp.seconds(),
                       cloud_.header.frame_id);
  }

  // The first field of `names` the cloud has, checked to fit in a point.
  [[nodiscard]] std::optional<Field> find(std::initializer_list<std::string_view> names) const {
    for (const std::string_view name : names)
      for (const PointField& f : cloud_.fields) {
        if (f.name != name) continue;
        const std::size_t size = type_size(f.datatype);
        if (size == 0)
          throw InputError(fmt::format("{}: field '{}' has datatype {}, not a PointField type", where(),
                                       f.name, f.datatype));
        if (std::uint64_t{f.offset} + size > cloud_.point_step)
          throw InputError(fmt::format("{}: field '{}' ({} at offset {}) does not fit in point_step {}",
                                       where(), f.name, type_name(f.datatype), f.offset, cloud_.point_step));
        return Field{name, f.offset, f.datatype, swap_};
      }
    return std::nullopt;
  }

  [[nodiscard]] Field coordinate(std::string_view name) const {
    const std::optional<Field> f = find({name});
    if (!f) {
      std::string present;
      for (const PointField& p : cloud_.fields) present += (present.empty() ? "" : ", ") + p.name;
      throw InputError(fmt::format("{}: no field '{}' (fields: {}); x, y and z are needed", where(), name,
                                   present.empty() ? "none" : present));
    }
    if (!is_float(f->type))
      throw InputError(fmt::format("{}: field '{}' is {}; x, y and z must be float32 or float64", where(),
                                   name, type_name(f->type)));
    return *f;
  }

  // Byte offset of each row (row_step apart; a single row may leave row_step 0), after checking the data
  // holds them all.
  [[nodiscard]] std::vector<std::uint64_t> rows() const {
    const PointCloud2& c = cloud_;
    const std::uint64_t row = std::uint64_t{c.width} * c.point_step;
    if (c.width > 0 && c.point_step == 0) throw InputError(fmt::format("{}: point_step is 0", where()));
    if (c.height > 1 && c.row_step < row)
      throw InputError(fmt::format("{}: row_step {} is less than width {} x point_step {}", where(),
                                   c.row_step, c.width, c.point_step));
    const std::uint64_t stride = c.height > 1 ? c.row_step : row;
    const std::uint64_t need = c.height == 0 || c.width == 0 ? 0 : (c.height - 1) * stride + row;
    if (c.data.size() < need)
      throw InputError(fmt::format("{}: {} bytes of data; {} x {} points of {} bytes (row_step {}) need {}",
                                   where(), c.data.size(), c.height, c.width, c.point_step, c.row_step,
                                   need));
    std::vector<std::uint64_t> out(c.width == 0 ? 0 : c.height);
    for (std::size_t r = 0; r < out.size(); ++r) out[r] = r * stride;
    return out;
  }

 private:
  const PointCloud2& cloud_;
  bool swap_;
};

// time = offset + unit * value
struct TimeRule {
  PointTimeReference reference = PointTimeReference::kNone;
  double unit = 0.0, offset = 0.0;
};

// The rule of the header comment, from the range [lo, hi] of the field's values.
std::optional<TimeRule> time_rule(double lo, double hi, double stamp, bool integer) {
  const std::vector<double> units = integer ? std::vector<double>{1e-9} : std::vector<double>{1.0, 1e-9};
  for (const double unit : units) {
    const double a = lo * unit, b = hi * unit;
    if (std::max(std::abs(a), std::abs(b)) <= kRelativeLimit_s)
      return TimeRule{PointTimeReference::kRelative, unit, stamp};
    if (std::max(std::abs(a - stamp), std::abs(b - stamp)) <= kAbsoluteLimit_s)
      return TimeRule{PointTimeReference::kAbsolute, unit, 0.0};
    if (b - a <= kMaxSweep_s) return TimeRule{PointTimeReference::kOtherClock, unit, stamp - a};
  }
  return std::nullopt;
}

std::uint8_t to_byte(double v) {
  if (!(v > 0.0)) return 0;  // also NaN
  return static_cast<std::uint8_t>(std::lround(std::min(v, 255.0)));
}

}  // namespace

PointCloudRevolution point_cloud_revolution(const PointCloud2& cloud, std::size_t index) {
  const CloudReader reader(cloud);
  const Field x = reader.coordinate("x"), y = reader.coordinate("y"), z = reader.coordinate("z");
  const std::optional<Field> time = reader.find({"time", "t", "timestamp", "offset_time"});
  const std::optional<Field> ring = reader.find({"ring", "channel", "line"});
  const std::optional<Field> intensity = reader.find({"reflectivity", "intensity"});
  const std::vector<std::uint64_t> rows = reader.rows();
  const double stamp = cloud.header.stamp.seconds();

  PointCloudRevolution out;
  LidarRevolution& rev = out.revolution;
  rev.index = index;
  rev.complete = true;
  rev.points.reserve(rows.size() * cloud.width);
  std::vector<double> raw_time;  // the time field's value of each point kept
  if (time) raw_time.reserve(rows.size() * cloud.width);
  for (const std::uint64_t row : rows)
    for (std::uint32_t i = 0; i < cloud.width; ++i) {
      const std::uint8_t* p = cloud.data.data() + row + std::uint64_t{i} * cloud.point_step;
      const double px = x.read(p), py = y.read(p), pz = z.read(p);
      const double t = time ? time->read(p) : 0.0;
      if (!std::isfinite(px) || !std::isfinite(py) || !std::isfinite(pz) ||
          (px == 0.0 && py == 0.0 && pz == 0.0) || !std::isfinite(t)) {
        ++out.skipped_points;
        continue;
      }
      LidarPoint q;
      q.x = static_cast<float>(px);
      q.y = static_cast<float>(py);
      q.z = static_cast<float>(pz);
      const double horizontal = std::hypot(px, py);
      q.distance = static_cast<float>(std::hypot(horizontal, pz));
      double azimuth = std::atan2(-py, px);  // clockwise from +x
      if (azimuth < 0.0) azimuth += kTwoPi;
      q.azimuth = static_cast<float>(azimuth);
      if (q.azimuth >= static_cast<float>(kTwoPi)) q.azimuth = 0.0f;  // rounded up to 2 pi in float
      q.elevation = static_cast<float>(std::atan2(pz, horizontal));
      if (ring) q.ring = q.laser_id = to_byte(ring->read(p));
      if (intensity) q.intensity = to_byte(intensity->read(p));
      q.time = stamp;
      rev.points.push_back(q);
      if (time) raw_time.push_back(t);
    }

  out.per_point_time = time.has_value();
  if (time && !raw_time.empty()) {
    const auto [lo, hi] = std::minmax_element(raw_time.begin(), raw_time.end());
    const std::optional<TimeRule> rule = time_rule(*lo, *hi, stamp, !is_float(time->type));
    if (rule) {
      out.time_reference = rule->reference;
      out.time_field = std::string(time->name);
      out.time_unit_s = rule->unit;
      for (std::size_t k = 0; k < rev.points.size(); ++k)
        rev.points[k].time = rule->offset + rule->unit * raw_time[k];
    } else {
      out.per_point_time = false;
      out.time_note = fmt::format(
          "field '{}' holds {} .. {}: neither offsets from the header stamp {:.6f} nor times near it nor one "
          "sweep; every point has the header stamp",
          time->name, *lo, *hi, stamp);
    }
  }

  rev.returns = rev.points.size();
  rev.start_time = rev.end_time = rev.first_return_time = rev.last_return_time = stamp;
  if (!rev.points.empty()) {
    const auto [first, last] =
        std::minmax_element(rev.points.begin(), rev.points.end(),
                            [](const LidarPoint& a, const LidarPoint& b) { return a.time < b.time; });
    rev.start_time = rev.first_return_time = first->time;
    rev.end_time = rev.last_return_time = last->time;
  }
  return out;
}

}  // namespace perennial::sensor::recording
