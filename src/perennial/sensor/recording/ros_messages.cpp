// Decoding and encoding of the ROS messages perennial uses. Each type lists its fields once (fields()
// below), for a Reader and a Writer alike, so that decoding and encoding cannot disagree; the two classes
// carry the differences between the serializations (ROS 1: packed little-endian, CDR: aligned, either
// endianness, strings NUL-terminated, no Header seq).
#include "perennial/sensor/recording/ros_messages.hpp"

#include <fmt/format.h>

#include <bit>
#include <cmath>
#include <concepts>
#include <cstring>
#include <limits>
#include <string_view>
#include <type_traits>

#include "perennial/core/error.hpp"

namespace perennial::sensor::recording {
namespace {

// The CDR encapsulation header (representation id, then 2 option bytes) and where alignment counts from.
constexpr std::size_t kCdrHeader = 4;
constexpr std::uint8_t kCdrBigEndian = 0x00, kCdrLittleEndian = 0x01;

// Least bytes one element takes in either serialization: bounds a sequence count by the bytes left, so a
// corrupt count fails cleanly instead of allocating gigabytes.
// PointField: name length, offset, datatype, count. TransformStamped: stamp, two string lengths, 7 doubles.
constexpr std::size_t kMinPointField = 4 + 4 + 1 + 4;
constexpr std::size_t kMinTransformStamped = 8 + 4 + 4 + 7 * 8;
constexpr std::size_t kMinVelodynePacket = 8 + 1206;

template <std::size_t N>
using UintOf = std::conditional_t<
    N == 1, std::uint8_t,
    std::conditional_t<N == 2, std::uint16_t, std::conditional_t<N == 4, std::uint32_t, std::uint64_t>>>;

template <class T>
concept Primitive = std::is_arithmetic_v<T> && !std::same_as<T, bool>;

class Reader {
 public:
  Reader(std::span<const std::uint8_t> data, Serialization s, const char* type)
      : data_(data), type_(type), cdr_(s == Serialization::kCdr) {
    if (!cdr_) return;
    need(kCdrHeader);
    if (data_[0] != 0x00 || (data_[1] != kCdrBigEndian && data_[1] != kCdrLittleEndian)) {
      throw InputError(fmt::format("{}: unsupported CDR encapsulation 0x{:02x}{:02x} (expected plain CDR)",
                                   type_, data_[0], data_[1]));
    }
    big_endian_ = data_[1] == kCdrBigEndian;
    pos_ = kCdrHeader;
  }

  [[nodiscard]] bool ros1() const { return !cdr_; }

  template <Primitive T>
  void value(T& v) {
    align(sizeof(T));
    need(sizeof(T));
    UintOf<sizeof(T)> u = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      u = static_cast<UintOf<sizeof(T)>>((u << 8) | data_[pos_ + (big_endian_ ? i : sizeof(T) - 1 - i)]);
    }
    pos_ += sizeof(T);
    v = std::bit_cast<T>(u);
  }
  void value(bool& v) {
    std::uint8_t b = 0;
    value(b);
    v = b != 0;
  }
  void value(std::string& s) {
    const std::size_t at = pos_;
    std::uint32_t n = 0;
    value(n);
    need(n);
    const auto* chars = reinterpret_cast<const char*>(data_.data() + pos_);
    pos_ += n;
    if (!cdr_ || n == 0) {  // CDR: a length of 0 is not what writers produce, but plainly means ""
      s.assign(chars, n);
      return;
    }
    if (chars[n - 1] != '\0') throw InputError(fmt::format("{}: string at byte {} lacks its NUL", type_, at));
    s.assign(chars, n - 1);
  }
  template <class T, std::size_t N>
  void value(std::array<T, N>& a) {
    for (T& v : a) value(v);
  }
  void value(std::array<std::uint8_t, 1206>& a) {
    need(a.size());
    std::memcpy(a.data(), data_.data() + pos_, a.size());
    pos_ += a.size();
  }
  void value(Time& t) {
    if (cdr_) {
      std::int32_t sec = 0;
      value(sec);
      t.sec = sec;
    } else {
      std::uint32_t sec = 0;
      value(sec);
      t.sec = sec;
    }
    value(t.nsec);
  }
  void value(Vector3& v) {
    value(v.x);
    value(v.y);
    value(v.z);
  }
  void value(Quaternion& q) {
    value(q.x);
    value(q.y);
    value(q.z);
    value(q.w);
  }
  /// uint8[]: one copy, not a loop.
  void blob(std::vector<std::uint8_t>& v) {
    v.resize(count(1));
    need(v.size());
    if (!v.empty()) std::memcpy(v.data(), data_.data() + pos_, v.size());
    pos_ += v.size();
  }
  template <class T, class F>
  void sequence(std::vector<T>& v, std::size_t min_element_size, F&& element) {
    v.resize(count(min_element_size));
    for (T& e : v) element(e);
  }

  /// The message must end here: ROS 1 packs it exactly; a CDR writer may pad it to a multiple of 4.
  void finish() const {
    const std::size_t left = data_.size() - pos_;
    if (left > (cdr_ ? 3U : 0U)) {
      throw InputError(
          fmt::format("{}: {} bytes left over after the message ends at byte {}", type_, left, pos_));
    }
  }

 private:
  std::size_t count(std::size_t min_element_size) {
    const std::size_t at = pos_;
    std::uint32_t n = 0;
    value(n);
    const std::size_t left = data_.size() - pos_;
    if (n > left / min_element_size) {
      throw InputError(fmt::format("{}: an array of {} elements at byte {} cannot fit in the {} bytes left",
                                   type_, n, at, left));
    }
    return n;
  }
  void align(std::size_t n) {
    if (!cdr_) return;
    const std::size_t pad = (n - (pos_ - kCdrHeader) % n) % n;
    need(pad);
    pos_ += pad;
  }
  void need(std::size_t n) const {
    if (n > data_.size() - pos_) {
      throw InputError(fmt::format("{}: truncated at byte {} of {}", type_, pos_ + n, data_.size()));
    }
  }

  std::span<const std::uint8_t> data_;
  const char* type_;
  bool cdr_;
  bool big_endian_ = false;
  std::size_t pos_ = 0;
};

/// Writes ROS 1, or CDR little-endian (what ROS 2 on x86 and ARM writes).
class Writer {
 public:
  Writer(Serialization s, const char* type, std::size_t reserve)
      : type_(type), cdr_(s == Serialization::kCdr) {
    out_.reserve(reserve + kCdrHeader + 8);
    if (cdr_) out_ = {0x00, kCdrLittleEndian, 0x00, 0x00};
  }

  [[nodiscard]] bool ros1() const { return !cdr_; }

  template <Primitive T>
  void value(T v) {
    align(sizeof(T));
    const auto u = std::bit_cast<UintOf<sizeof(T)>>(v);
    for (std::size_t i = 0; i < sizeof(T); ++i) out_.push_back(static_cast<std::uint8_t>(u >> (8 * i)));
  }
  void value(bool v) { value(static_cast<std::uint8_t>(v ? 1 : 0)); }
  void value(const std::string& s) {
    value(length(s.size() + (cdr_ ? 1 : 0)));
    out_.insert(out_.end(), s.begin(), s.end());
    if (cdr_) out_.push_back(0);
  }
  template <class T, std::size_t N>
  void value(const std::array<T, N>& a) {
    for (const T& v : a) value(v);
  }
  void value(const std::array<std::uint8_t, 1206>& a) { out_.insert(out_.end(), a.begin(), a.end()); }
  void value(const Time& t) {
    if (cdr_) {
      value(narrow<std::int32_t>(t.sec, "int32 (ROS 2)"));
    } else {
      value(narrow<std::uint32_t>(t.sec, "uint32 (ROS 1)"));
    }
    value(t.nsec);
  }
  void value(const Vector3& v) {
    value(v.x);
    value(v.y);
    value(v.z);
  }
  void value(const Quaternion& q) {
    value(q.x);
    value(q.y);
    value(q.z);
    value(q.w);
  }
  void blob(const std::vector<std::uint8_t>& v) {
    value(length(v.size()));
    out_.insert(out_.end(), v.begin(), v.end());
  }
  template <class T, class F>
  void sequence(const std::vector<T>& v, std::size_t /*min_element_size*/, F&& element) {
    value(length(v.size()));
    for (const T& e : v) element(e);
  }

  /// CDR: zero padding to a multiple of 4 bytes, as Fast DDS writes it (rosbag2 files hold such padding).
  std::vector<std::uint8_t> take() && {
    if (cdr_) out_.resize((out_.size() + 3) / 4 * 4, 0);
    return std::move(out_);
  }

 private:
  std::uint32_t length(std::size_t n) const {
    if (n > std::numeric_limits<std::uint32_t>::max()) {
      throw InputError(fmt::format("{}: {} elements do not fit a uint32 length", type_, n));
    }
    return static_cast<std::uint32_t>(n);
  }
  template <class T>
  T narrow(std::int64_t sec, const char* what) const {
    if (sec < std::numeric_limits<T>::min() || sec > std::numeric_limits<T>::max()) {
      throw InputError(fmt::format("{}: stamp sec {} does not fit {}", type_, sec, what));
    }
    return static_cast<T>(sec);
  }
  void align(std::size_t n) {
    if (cdr_) out_.resize(out_.size() + (n - (out_.size() - kCdrHeader) % n) % n, 0);
  }

  const char* type_;
  bool cdr_;
  std::vector<std::uint8_t> out_;
};

// ---- the fields of each type, in .msg order, for Reader (M non-const) and Writer (M const) ----

template <class M, class T>
concept Is = std::same_as<std::remove_const_t<M>, T>;

template <class IO, Is<Header> M>
void fields(IO& io, M& h) {
  if (io.ros1()) io.value(h.seq);  // ROS 2's std_msgs/Header has no seq
  io.value(h.stamp);
  io.value(h.frame_id);
}

template <class IO, Is<PointCloud2> M>
void fields(IO& io, M& m) {
  fields(io, m.header);
  io.value(m.height);
  io.value(m.width);
  io.sequence(m.fields, kMinPointField, [&io](auto& f) {
    io.value(f.name);
    io.value(f.offset);
    io.value(f.datatype);
    io.value(f.count);
  });
  io.value(m.is_bigendian);
  io.value(m.point_step);
  io.value(m.row_step);
  io.blob(m.data);
  io.value(m.is_dense);
}

template <class IO, Is<VelodyneScan> M>
void fields(IO& io, M& m) {
  fields(io, m.header);
  io.sequence(m.packets, kMinVelodynePacket, [&io](auto& p) {
    io.value(p.stamp);
    io.value(p.data);
  });
}

template <class IO, Is<Odometry> M>
void fields(IO& io, M& m) {
  fields(io, m.header);
  io.value(m.child_frame_id);
  io.value(m.position);
  io.value(m.orientation);
  io.value(m.pose_covariance);
  io.value(m.linear);
  io.value(m.angular);
  io.value(m.twist_covariance);
}

template <class IO, Is<Imu> M>
void fields(IO& io, M& m) {
  fields(io, m.header);
  io.value(m.orientation);
  io.value(m.orientation_covariance);
  io.value(m.angular_velocity);
  io.value(m.angular_velocity_covariance);
  io.value(m.linear_acceleration);
  io.value(m.linear_acceleration_covariance);
}

template <class IO, Is<NavSatFix> M>
void fields(IO& io, M& m) {
  fields(io, m.header);
  io.value(m.status);  // sensor_msgs/NavSatStatus: int8 status, uint16 service
  io.value(m.service);
  io.value(m.latitude);
  io.value(m.longitude);
  io.value(m.altitude);
  io.value(m.position_covariance);
  io.value(m.position_covariance_type);
}

template <class IO, Is<TFMessage> M>
void fields(IO& io, M& m) {
  io.sequence(m.transforms, kMinTransformStamped, [&io](auto& t) {
    fields(io, t.header);
    io.value(t.child_frame_id);
    io.value(t.translation);
    io.value(t.rotation);
  });
}

template <class M>
M decode_as(std::span<const std::uint8_t> data, Serialization s, const char* type) {
  Reader r(data, s, type);
  M m;
  fields(r, m);
  r.finish();
  return m;
}

template <class M>
std::vector<std::uint8_t> encode_as(const M& m, Serialization s, const char* type, std::size_t reserve) {
  Writer w(s, type, reserve);
  fields(w, m);
  return std::move(w).take();
}

}  // namespace

Time Time::from_seconds(double s) {
  // Beyond +-2^62 s no int64 holds the seconds (and no recording reaches anywhere near).
  if (!std::isfinite(s) || std::abs(s) > 4.6e18) {
    throw InputError(fmt::format("Time::from_seconds: {} s is no representable time", s));
  }
  const double whole = std::floor(s);
  Time t{static_cast<std::int64_t>(whole), static_cast<std::uint32_t>(std::llround((s - whole) * 1e9))};
  if (t.nsec >= 1'000'000'000U) {  // s just below a whole second rounds up to it
    ++t.sec;
    t.nsec -= 1'000'000'000U;
  }
  return t;
}

PointCloud2 decode_point_cloud2(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<PointCloud2>(data, s, types::kPointCloud2);
}
VelodyneScan decode_velodyne_scan(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<VelodyneScan>(data, s, types::kVelodyneScan);
}
Odometry decode_odometry(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<Odometry>(data, s, types::kOdometry);
}
Imu decode_imu(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<Imu>(data, s, types::kImu);
}
NavSatFix decode_nav_sat_fix(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<NavSatFix>(data, s, types::kNavSatFix);
}
TFMessage decode_tf_message(std::span<const std::uint8_t> data, Serialization s) {
  return decode_as<TFMessage>(data, s, types::kTFMessage);
}

std::vector<std::uint8_t> encode(const PointCloud2& m, Serialization s) {
  return encode_as(m, s, types::kPointCloud2, 128 + m.data.size() + 32 * m.fields.size());
}
std::vector<std::uint8_t> encode(const VelodyneScan& m, Serialization s) {
  return encode_as(m, s, types::kVelodyneScan, 64 + (kMinVelodynePacket + 2) * m.packets.size());
}
std::vector<std::uint8_t> encode(const Odometry& m, Serialization s) {
  return encode_as(m, s, types::kOdometry, 720);
}
std::vector<std::uint8_t> encode(const Imu& m, Serialization s) { return encode_as(m, s, types::kImu, 360); }
std::vector<std::uint8_t> encode(const NavSatFix& m, Serialization s) {
  return encode_as(m, s, types::kNavSatFix, 160);
}
std::vector<std::uint8_t> encode(const TFMessage& m, Serialization s) {
  return encode_as(m, s, types::kTFMessage, 8 + 128 * m.transforms.size());
}

}  // namespace perennial::sensor::recording
