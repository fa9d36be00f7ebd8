#include "perennial/sensor/dataset/csv_io.hpp"

#include <fmt/format.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <string_view>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"

namespace perennial::sensor {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  return s;
}

/// Parses "a,b,c" into exactly N finite doubles; returns an error message or nullopt.
template <std::size_t N>
std::optional<std::string> parse_row(std::string_view line, std::array<double, N>& out) {
  std::size_t column = 0;
  std::size_t pos = 0;
  while (true) {
    const std::size_t comma = line.find(',', pos);
    const std::string_view field =
        trim(line.substr(pos, comma == std::string_view::npos ? line.npos : comma - pos));
    if (column >= N) return fmt::format("expected {} columns, got more", N);
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || ec != std::errc() || ptr != field.data() + field.size())
      return fmt::format("column {}: '{}' is not a number", column + 1, field);
    if (!std::isfinite(value)) return fmt::format("column {}: non-finite value '{}'", column + 1, field);
    out[column++] = value;
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (column != N) return fmt::format("expected {} columns, got {}", N, column);
  return std::nullopt;
}

/// Opens a file for writing with a large buffer; throws InputError naming it on failure.
struct CsvWriter {
  explicit CsvWriter(const std::filesystem::path& file) : path(file), f(std::fopen(file.c_str(), "wb")) {
    if (!f) throw InputError(fmt::format("{}: cannot open for writing", file.string()));
    std::setvbuf(f, nullptr, _IOFBF, 1 << 20);
  }
  ~CsvWriter() {
    if (f) std::fclose(f);
  }
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void line(std::string_view s) {
    if (std::fwrite(s.data(), 1, s.size(), f) != s.size() || std::fputc('\n', f) == EOF)
      throw InputError(fmt::format("{}: write failed", path.string()));
  }
  void finish() {
    const int rc = std::fclose(f);
    f = nullptr;
    if (rc != 0) throw InputError(fmt::format("{}: write failed", path.string()));
  }
  std::filesystem::path path;
  std::FILE* f;
};

// What each file holds: its column count, header and how a row of numbers becomes a T (or an error).
template <typename T>
struct CsvTraits;

template <>
struct CsvTraits<WheelSpeeds> {
  static constexpr std::size_t kColumns = 5;
  static constexpr const char* kHeader = kWheelSpeedsHeader;
  static std::optional<std::string> make(const std::array<double, 5>& v, WheelSpeeds& r) {
    r = {v[0], v[1], v[2], v[3], v[4]};
    return std::nullopt;
  }
};

template <>
struct CsvTraits<ImuSample> {
  static constexpr std::size_t kColumns = 4;
  static constexpr const char* kHeader = kImuHeader;
  static std::optional<std::string> make(const std::array<double, 4>& v, ImuSample& r) {
    r = {v[0], v[1], v[2], v[3]};
    return std::nullopt;
  }
};

template <>
struct CsvTraits<GpsFix> {
  static constexpr std::size_t kColumns = 8;
  static constexpr const char* kHeader = kGpsHeader;
  static std::optional<std::string> make(const std::array<double, 8>& v, GpsFix& r) {
    if (v[1] < -90.0 || v[1] > 90.0) return fmt::format("latitude {} out of [-90, 90]", v[1]);
    if (v[2] < -180.0 || v[2] > 180.0) return fmt::format("longitude {} out of [-180, 180]", v[2]);
    if (v[4] < 0.0 || v[5] < 0.0 || v[6] < 0.0) return std::string("negative sigma");
    const double q = v[7];
    if (q != 0.0 && q != 1.0 && q != 2.0 && q != 4.0 && q != 5.0)
      return fmt::format(
          "quality {} is not one of 0 (none), 1 (single), 2 (dgps), 4 (rtk fixed), 5 (rtk float)", q);
    r = {v[0], v[1], v[2], v[3], v[4], v[5], v[6], static_cast<GpsFix::Quality>(static_cast<int>(q))};
    return std::nullopt;
  }
};

template <>
struct CsvTraits<TruePose> {
  static constexpr std::size_t kColumns = 7;
  static constexpr const char* kHeader = kTruePoseHeader;
  static std::optional<std::string> make(const std::array<double, 7>& v, TruePose& r) {
    r = {v[0], v[1], v[2], v[3], v[4], v[5], v[6]};
    return std::nullopt;
  }
};

template <typename T>
std::vector<T> read_all(const std::filesystem::path& file, const CsvReadOptions& options,
                        CsvReadReport* report) {
  CsvStream<T> stream(file, options);
  std::vector<T> rows;
  while (std::optional<T> row = stream.next()) rows.push_back(*row);
  if (report != nullptr) *report = stream.report();
  return rows;
}

}  // namespace

template <typename T>
struct CsvStream<T>::State {
  std::filesystem::path file;
  CsvReadOptions options;
  std::ifstream in;
  std::string line;
  std::size_t line_no = 0;
  double last_stamp = -INFINITY;
  CsvReadReport report;
};

template <typename T>
CsvStream<T>::CsvStream(const std::filesystem::path& file, const CsvReadOptions& options)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.file = file;
  s.options = options;
  io::require_regular_file(file, "CSV file");
  s.in.open(file, std::ios::binary);
  if (!s.in) throw InputError(fmt::format("{}: cannot open for reading", file.string()));
  while (std::getline(s.in, s.line)) {  // the first line that is not a comment is the header
    ++s.line_no;
    const std::string_view text = trim(s.line);
    if (text.empty() || text.front() == '#') continue;
    if (text != CsvTraits<T>::kHeader)
      throw InputError(fmt::format("{}:{}: bad header '{}', expected '{}'", file.string(), s.line_no, text,
                                   CsvTraits<T>::kHeader));
    return;
  }
  throw InputError(fmt::format("{}: empty file, expected header '{}'", file.string(), CsvTraits<T>::kHeader));
}

template <typename T>
CsvStream<T>::~CsvStream() = default;
template <typename T>
CsvStream<T>::CsvStream(CsvStream&&) noexcept = default;
template <typename T>
CsvStream<T>& CsvStream<T>::operator=(CsvStream&&) noexcept = default;

template <typename T>
const CsvReadReport& CsvStream<T>::report() const {
  return state_->report;
}

template <typename T>
std::optional<T> CsvStream<T>::next() {
  State& s = *state_;
  constexpr std::size_t N = CsvTraits<T>::kColumns;
  while (std::getline(s.in, s.line)) {
    ++s.line_no;
    const std::string_view text = trim(s.line);
    if (text.empty() || text.front() == '#') continue;
    std::array<double, N> values{};
    std::optional<std::string> error = parse_row<N>(text, values);
    T row{};
    if (!error) error = CsvTraits<T>::make(values, row);
    if (!error && !(values[0] > s.last_stamp))
      error = fmt::format("timestamp {:.6f} does not increase (previous {:.6f})", values[0], s.last_stamp);
    if (error) {
      const std::string message = fmt::format("{}:{}: {}", s.file.string(), s.line_no, *error);
      if (!s.options.skip_bad_rows) throw InputError(message);
      s.report.skipped.push_back(message);
      continue;
    }
    s.last_stamp = values[0];
    ++s.report.rows_read;
    return row;
  }
  return std::nullopt;
}

template class CsvStream<WheelSpeeds>;
template class CsvStream<ImuSample>;
template class CsvStream<GpsFix>;
template class CsvStream<TruePose>;

std::vector<WheelSpeeds> read_wheel_speeds_csv(const std::filesystem::path& file,
                                               const CsvReadOptions& options, CsvReadReport* report) {
  return read_all<WheelSpeeds>(file, options, report);
}

std::vector<ImuSample> read_imu_csv(const std::filesystem::path& file, const CsvReadOptions& options,
                                    CsvReadReport* report) {
  return read_all<ImuSample>(file, options, report);
}

std::vector<GpsFix> read_gps_csv(const std::filesystem::path& file, const CsvReadOptions& options,
                                 CsvReadReport* report) {
  return read_all<GpsFix>(file, options, report);
}

std::vector<TruePose> read_true_pose_csv(const std::filesystem::path& file, const CsvReadOptions& options,
                                         CsvReadReport* report) {
  return read_all<TruePose>(file, options, report);
}

void write_wheel_speeds_csv(const std::filesystem::path& file, const std::vector<WheelSpeeds>& rows) {
  CsvWriter w(file);
  w.line(kWheelSpeedsHeader);
  for (const auto& r : rows)
    w.line(fmt::format("{:.6f},{:.5f},{:.5f},{:.5f},{:.5f}", r.stamp, r.front_left, r.front_right,
                       r.rear_left, r.rear_right));
  w.finish();
}

void write_imu_csv(const std::filesystem::path& file, const std::vector<ImuSample>& rows) {
  CsvWriter w(file);
  w.line(kImuHeader);
  for (const auto& r : rows)
    w.line(fmt::format("{:.6f},{:.8f},{:.8f},{:.8f}", r.stamp, r.gyro_x, r.gyro_y, r.gyro_z));
  w.finish();
}

void write_gps_csv(const std::filesystem::path& file, const std::vector<GpsFix>& rows) {
  CsvWriter w(file);
  w.line(kGpsHeader);
  for (const auto& r : rows)
    w.line(fmt::format("{:.6f},{:.10f},{:.10f},{:.4f},{:.4f},{:.4f},{:.4f},{}", r.stamp, r.latitude_deg,
                       r.longitude_deg, r.altitude_m, r.sigma_east_m, r.sigma_north_m, r.sigma_up_m,
                       static_cast<int>(r.quality)));
  w.finish();
}

void write_true_pose_csv(const std::filesystem::path& file, const std::vector<TruePose>& rows) {
  CsvWriter w(file);
  w.line(kTruePoseHeader);
  for (const auto& r : rows)
    w.line(fmt::format("{:.6f},{:.5f},{:.5f},{:.5f},{:.7f},{:.7f},{:.7f}", r.stamp, r.x, r.y, r.z, r.roll,
                       r.pitch, r.yaw));
  w.finish();
}

}  // namespace perennial::sensor
