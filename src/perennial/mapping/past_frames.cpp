#include "perennial/mapping/past_frames.hpp"

#include <array>
#include <stdexcept>
#include <type_traits>

namespace perennial::mapping {
namespace {

static_assert(std::is_trivially_copyable_v<Point2f>);

// The fixed part of a spilled scan: stamp, sensor origin, covariance, then the two counts.
constexpr std::size_t kHead = 1 + 2 + 9;

// An empty vector's data() may be null, which fwrite / fread must not be given even for 0 elements.
bool write_all(const void* data, std::size_t size, std::size_t n, std::FILE* f) {
  return n == 0 || std::fwrite(data, size, n, f) == n;
}
bool read_all(void* data, std::size_t size, std::size_t n, std::FILE* f) {
  return n == 0 || std::fread(data, size, n, f) == n;
}

}  // namespace

PastFrames::~PastFrames() {
  if (file_ != nullptr) std::fclose(file_);
}

bool PastFrames::write(const OccupancyVector& s) {
  if (no_file_) return false;
  if (file_ == nullptr) file_ = std::tmpfile();
  if (file_ == nullptr) {
    no_file_ = true;
    return false;
  }
  std::array<double, kHead> head{s.stamp, s.sensor_origin_car.x, s.sensor_origin_car.y};
  for (int i = 0; i < 9; ++i) head[3 + static_cast<std::size_t>(i)] = s.pose_covariance(i / 3, i % 3);
  const std::array<std::uint64_t, 2> counts{s.points.size(), s.free_from.size()};
  const bool ok = std::fseek(file_, end_, SEEK_SET) == 0 &&
                  std::fwrite(head.data(), sizeof(double), head.size(), file_) == head.size() &&
                  std::fwrite(counts.data(), sizeof(std::uint64_t), 2, file_) == 2 &&
                  write_all(s.points.data(), sizeof(Point2f), s.points.size(), file_) &&
                  write_all(s.free_from.data(), sizeof(float), s.free_from.size(), file_);
  if (!ok) {  // a full /tmp: this and the later scans in memory (the ones written stay readable)
    no_file_ = true;
    return false;
  }
  end_ += static_cast<std::int64_t>(sizeof(double) * head.size() + sizeof(std::uint64_t) * 2 +
                                    sizeof(Point2f) * s.points.size() + sizeof(float) * s.free_from.size());
  return true;
}

void PastFrames::push(const OccupancyVector& scan, const Pose2& pose) {
  const std::int64_t offset = end_;
  if (write(scan)) {
    entries_.push_back({scan.stamp, pose, offset});
  } else {
    memory_.push_back(scan);
    entries_.push_back({scan.stamp, pose, -static_cast<std::int64_t>(memory_.size())});
  }
}

OccupancyVector PastFrames::scan(std::size_t i) const {
  OccupancyVector s;
  read_scan(i, s);
  return s;
}

void PastFrames::read_scan(std::size_t i, OccupancyVector& s) const {
  const Entry& e = entries_.at(i);
  if (e.offset < 0) {
    s = memory_[static_cast<std::size_t>(-e.offset - 1)];
    return;
  }
  std::array<double, kHead> head{};
  std::array<std::uint64_t, 2> counts{};
  bool ok = std::fflush(file_) == 0 && std::fseek(file_, e.offset, SEEK_SET) == 0 &&
            std::fread(head.data(), sizeof(double), head.size(), file_) == head.size() &&
            std::fread(counts.data(), sizeof(std::uint64_t), 2, file_) == 2;
  if (ok) {
    s.stamp = head[0];
    s.sensor_origin_car = {head[1], head[2]};
    for (int k = 0; k < 9; ++k) s.pose_covariance(k / 3, k % 3) = head[3 + static_cast<std::size_t>(k)];
    s.points.resize(counts[0]);
    s.free_from.resize(counts[1]);
    ok = read_all(s.points.data(), sizeof(Point2f), counts[0], file_) &&
         read_all(s.free_from.data(), sizeof(float), counts[1], file_);
  }
  if (!ok)
    throw std::runtime_error("map builder: cannot read back a loop-closure scan from its temporary file");
}

}  // namespace perennial::mapping
