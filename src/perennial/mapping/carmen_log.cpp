#include "perennial/mapping/carmen_log.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <streambuf>
#include <system_error>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::mapping {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += (c == '\'') ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// The decompressed bytes of a .gz (zlib) or .bz2 file (libbz2 is not linked into the library: the bzip2
// tool, present on Debian, decompresses) as a stream, 64 kB at a time. A few kilobytes of bzip2 can expand
// to gigabytes: past kMaxExpansion times the compressed size (or kMaxDecompressed) it is refused.
class DecompressedBuf : public std::streambuf {
 public:
  static constexpr std::uint64_t kMaxDecompressed = std::uint64_t{2} << 30;  // 2 GiB
  static constexpr std::uint64_t kMaxExpansion = 1000;
  static constexpr std::uint64_t kMinLimit = std::uint64_t{1} << 20;  // tiny files: 1 MiB

  DecompressedBuf(const std::filesystem::path& file, bool bz2) : file_(file) {
    if (!std::filesystem::exists(file)) throw InputError(fmt::format("{}: no such file", file.string()));
    io::require_regular_file(file, "log");
    std::error_code ec;
    const std::uintmax_t size = std::filesystem::file_size(file, ec);
    limit_ = std::min(kMaxDecompressed,
                      std::max(kMinLimit, kMaxExpansion * static_cast<std::uint64_t>(ec ? 0 : size)));
    if (bz2) {
      const std::string cmd = "bzip2 -dc " + shell_quote(file.string()) + " 2>/dev/null";
      pipe_ = ::popen(cmd.c_str(), "r");
      if (pipe_ == nullptr) throw InputError(fmt::format("{}: cannot run bzip2 -dc", file.string()));
    } else {
      gz_ = gzopen(file.c_str(), "rb");
      if (gz_ == nullptr) throw InputError(fmt::format("{}: cannot open", file.string()));
    }
  }
  ~DecompressedBuf() override {
    if (pipe_ != nullptr) ::pclose(pipe_);
    if (gz_ != nullptr) gzclose(gz_);
  }
  DecompressedBuf(const DecompressedBuf&) = delete;
  DecompressedBuf& operator=(const DecompressedBuf&) = delete;

  /// At the end of the stream: throws when the decompressor failed.
  void finish() {
    if (refused_) return;  // the decompressor was stopped: its status says nothing
    if (pipe_ != nullptr) {
      const int status = ::pclose(pipe_);
      pipe_ = nullptr;
      if (status != 0)
        throw InputError(fmt::format("{}: bzip2 decompression failed (is bzip2 installed? status {})",
                                     file_.string(), status));
    }
    if (gz_ != nullptr) {
      int err = 0;
      const char* msg = gzerror(gz_, &err);
      const std::string what = msg != nullptr ? msg : "";
      gzclose(gz_);
      gz_ = nullptr;
      if (err != Z_OK && err != Z_STREAM_END)
        throw InputError(fmt::format("{}: gzip decompression failed: {}", file_.string(), what));
    }
  }

 protected:
  int_type underflow() override {
    std::size_t n = 0;
    if (pipe_ != nullptr) {
      n = std::fread(buf_.data(), 1, buf_.size(), pipe_);
    } else if (gz_ != nullptr) {
      const int r = gzread(gz_, buf_.data(), static_cast<unsigned>(buf_.size()));
      if (r < 0) {
        int err = 0;
        const char* msg = gzerror(gz_, &err);
        throw InputError(fmt::format("{}: gzip decompression failed: {}", file_.string(), msg ? msg : ""));
      }
      n = static_cast<std::size_t>(r);
    }
    if (n == 0) return traits_type::eof();
    total_ += n;
    refused_ = total_ > limit_;
    if (refused_)
      throw InputError(
          fmt::format("{}: decompresses to more than {} bytes ({} times its size, at most 2 GiB): "
                      "refused as a decompression bomb",
                      file_.string(), limit_, kMaxExpansion));
    setg(buf_.data(), buf_.data(), buf_.data() + n);
    return traits_type::to_int_type(buf_[0]);
  }

 private:
  std::filesystem::path file_;
  gzFile gz_ = nullptr;
  FILE* pipe_ = nullptr;
  std::uint64_t limit_ = 0;
  std::uint64_t total_ = 0;
  bool refused_ = false;
  std::array<char, 1 << 16> buf_{};
};

bool compressed(const std::filesystem::path& file, bool& bz2) {
  const std::string ext = file.extension().string();
  bz2 = ext == ".bz2";
  return bz2 || ext == ".gz";
}

class Fields {
 public:
  Fields(std::string_view line, std::string_view source, std::size_t line_no)
      : source_(source), line_no_(line_no) {
    std::size_t i = 0;
    while (i < line.size()) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
      const std::size_t b = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
      if (i > b) tokens_.push_back(line.substr(b, i - b));
    }
  }
  [[nodiscard]] std::size_t size() const { return tokens_.size(); }
  [[nodiscard]] std::string_view str(std::size_t i) const { return tokens_[i]; }
  [[nodiscard]] double num(std::size_t i) const {
    if (i >= tokens_.size()) fail(fmt::format("{} message cut short (field {} missing)", tokens_[0], i));
    double v = 0.0;
    const std::string_view t = tokens_[i];
    const auto [p, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (ec != std::errc() || p != t.data() + t.size() || !std::isfinite(v))
      fail(fmt::format("{} field {} is not a finite number: '{}'", tokens_[0], i, t));
    return v;
  }
  [[nodiscard]] std::size_t count(std::size_t i, std::size_t max) const {
    const double v = num(i);
    if (v < 0 || v > static_cast<double>(max) || v != std::floor(v))
      fail(fmt::format("{} field {}: bad reading count '{}'", tokens_[0], i, tokens_[i]));
    return static_cast<std::size_t>(v);
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}:{}: {}", source_, line_no_, what));
  }

 private:
  std::vector<std::string_view> tokens_;
  std::string_view source_;
  std::size_t line_no_;
};

void add_points(CarmenScan& s, const Fields& f, std::size_t first, std::size_t n, double start_angle,
                double step, const CarmenReadOptions& o, double laser_offset, CarmenReport& rep) {
  s.beams = n;
  s.scan.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = f.num(first + i);
    if (r <= o.min_range_m || r >= o.max_range_m) {
      ++rep.dropped_readings;
      continue;
    }
    const double a = start_angle + static_cast<double>(i) * step;
    s.scan.points.push_back(
        {static_cast<float>(laser_offset + r * std::cos(a)), static_cast<float>(r * std::sin(a))});
  }
  s.scan.sensor_origin_car = {laser_offset, 0.0};
  rep.points += s.scan.points.size();
}

}  // namespace

std::string read_text_maybe_compressed(const std::filesystem::path& file) {
  bool bz2 = false;
  if (compressed(file, bz2)) {
    DecompressedBuf buf(file, bz2);
    std::string out;
    std::array<char, 1 << 16> chunk{};
    std::streamsize n = 0;
    while ((n = buf.sgetn(chunk.data(), static_cast<std::streamsize>(chunk.size()))) > 0)
      out.append(chunk.data(), static_cast<std::size_t>(n));
    buf.finish();
    return out;
  }
  io::require_regular_file(file, "log");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", file.string()));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

CarmenLog read_carmen_log(const std::filesystem::path& file, const CarmenReadOptions& options,
                          bool require_odometry) {
  bool bz2 = false;
  if (compressed(file, bz2)) {  // streamed: the decompressed text is never held whole
    DecompressedBuf buf(file, bz2);
    std::istream in(&buf);
    in.exceptions(std::ios::badbit);  // the buffer's InputError (a decompression bomb) passes through
    CarmenLog log;
    try {
      log = read_carmen_log(in, file.string(), options, require_odometry);
    } catch (const InputError&) {
      buf.finish();  // a failed decompression is the cause to report
      throw;
    }
    buf.finish();
    return log;
  }
  io::require_regular_file(file, "log");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", file.string()));
  return read_carmen_log(in, file.string(), options, require_odometry);
}

CarmenLog read_carmen_log(std::istream& in, std::string_view source, const CarmenReadOptions& options,
                          bool require_odometry) {
  CarmenLog log;
  CarmenReport& rep = log.report;
  // PARAM lines come first in these logs, but a laser offset given later still applies to every scan:
  // the points are shifted after reading when the offset changes.
  std::string line;
  std::size_t line_no = 0;
  bool have_odometry_pose = false;
  double last_scan = -std::numeric_limits<double>::infinity(), last_odom = last_scan;
  struct Raw {
    std::size_t index;
    Pose2 laser_pose;
  };
  std::vector<Raw> raw;
  while (std::getline(in, line)) {
    ++line_no;
    ++rep.lines;
    if (line.empty() || line[0] == '#') continue;
    const Fields f(line, source, line_no);
    if (f.size() == 0) continue;
    const std::string_view kind = f.str(0);
    if (kind == "PARAM") {
      ++rep.params;
      if (f.size() >= 3) log.params[std::string(f.str(1))] = std::string(f.str(2));
    } else if (kind == "ODOM") {
      ++rep.odom;
      if (f.size() < 8) f.fail("ODOM message cut short (need x y theta tv rv accel timestamp)");
      CarmenOdometry o{f.num(7), {f.num(1), f.num(2), normalize_angle(f.num(3))}, f.num(4), f.num(5)};
      if (o.stamp <= last_odom) ++rep.odom_stamps_backwards;
      last_odom = o.stamp;
      log.odometry.push_back(o);
    } else if (kind == "FLASER") {
      ++rep.flaser;
      const std::size_t n = f.count(1, 100000);
      if (f.size() < 2 + n + 7) f.fail(fmt::format("FLASER with {} readings is cut short", n));
      CarmenScan s;
      s.line = line_no;
      s.stamp = f.num(2 + n + 6);
      const double step = options.spacing == BeamSpacing::kPiOverN
                              ? std::numbers::pi / static_cast<double>(n)
                              : std::numbers::pi / static_cast<double>(n - 1);
      add_points(s, f, 2, n, -std::numbers::pi / 2.0, step, options, 0.0, rep);
      // Both poses of these raw logs are the raw odometry of the laser; the second one is "odom".
      raw.push_back(
          {log.scans.size(), {f.num(2 + n + 3), f.num(2 + n + 4), normalize_angle(f.num(2 + n + 5))}});
      // A log whose poses are all zero carries no odometry (the first scans of a log are at zero).
      const Pose2& lp = raw.back().laser_pose;
      if (lp.x != 0.0 || lp.y != 0.0 || lp.yaw != 0.0) have_odometry_pose = true;
      if (s.stamp <= last_scan) ++rep.scan_stamps_backwards;
      last_scan = s.stamp;
      s.scan.stamp = s.stamp;
      log.scans.push_back(std::move(s));
    } else if (kind == "ROBOTLASER1") {
      ++rep.robotlaser;
      // laser_type start_angle fov resolution max_range accuracy remission_mode n r_1..r_n m rem_1..rem_m
      // laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv fwd side turn_axis timestamp host
      // logger
      const std::size_t n = f.count(8, 100000);
      const std::size_t m = f.count(9 + n, 100000);
      const std::size_t tail = 10 + n + m;
      if (f.size() < tail + 12) f.fail(fmt::format("ROBOTLASER1 with {} readings is cut short", n));
      CarmenScan s;
      s.line = line_no;
      s.stamp = f.num(tail + 11);
      const double start = f.num(2), res = f.num(4);
      const double max_range = f.num(5);
      CarmenReadOptions o = options;
      if (max_range > 0.0) o.max_range_m = std::min(o.max_range_m, max_range);
      // The message gives the laser pose and the robot pose: the laser's place on the robot follows.
      const Pose2 laser{f.num(tail), f.num(tail + 1), normalize_angle(f.num(tail + 2))};
      const Pose2 robot{f.num(tail + 3), f.num(tail + 4), normalize_angle(f.num(tail + 5))};
      const Pose2 T_robot_laser = robot.inverse().compose(laser);
      add_points(s, f, 9, n, start, res, o, 0.0, rep);
      for (Point2f& p : s.scan.points) {
        const Vec2 q = T_robot_laser.apply({p.x, p.y});
        p = {static_cast<float>(q.x), static_cast<float>(q.y)};
      }
      s.scan.sensor_origin_car = {T_robot_laser.x, T_robot_laser.y};
      s.odometry = robot;
      if (robot.x != 0.0 || robot.y != 0.0 || robot.yaw != 0.0) have_odometry_pose = true;
      if (s.stamp <= last_scan) ++rep.scan_stamps_backwards;
      last_scan = s.stamp;
      s.scan.stamp = s.stamp;
      log.scans.push_back(std::move(s));
    } else {
      ++rep.other;
    }
  }
  if (log.scans.empty())
    throw InputError(fmt::format("{}: no laser scan (FLASER or ROBOTLASER1) in the log", source));
  if (require_odometry && !have_odometry_pose && log.odometry.empty())
    throw InputError(
        fmt::format("{}: no odometry (no ODOM message and no laser message with an odometry pose)", source));
  // FLASER: the laser sits at x = offset on the robot; the poses in the message are the laser's.
  double offset = options.laser_offset_m;
  if (std::isnan(offset)) {
    offset = 0.0;
    if (const auto it = log.params.find("robot_frontlaser_offset"); it != log.params.end()) {
      const auto [p, ec] = std::from_chars(it->second.data(), it->second.data() + it->second.size(), offset);
      if (ec != std::errc() || !std::isfinite(offset))
        throw InputError(
            fmt::format("{}: PARAM robot_frontlaser_offset '{}' is not a number", source, it->second));
    }
  }
  log.laser_offset_m = offset;
  for (const Raw& r : raw) {
    CarmenScan& s = log.scans[r.index];
    for (Point2f& p : s.scan.points) p.x = static_cast<float>(p.x + offset);
    s.scan.sensor_origin_car = {offset, 0.0};
    s.odometry =
        r.laser_pose.compose(Pose2{-offset, 0.0, 0.0});  // T_odom_robot = T_odom_laser * T_laser_robot
  }
  return log;
}

}  // namespace perennial::mapping
