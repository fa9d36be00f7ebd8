#pragma once
// CSV files of a day folder (wheel_speeds.csv, imu.csv, gps.csv, true_pose.csv): one header row naming
// the columns with their units, then one measurement per row. The readers are strict: a wrong header, a
// row with the wrong column count, an unparsable or non-finite number, an unknown GPS quality or a
// timestamp that does not increase throws perennial::InputError naming the file and the line.
//
// Recovery: with CsvReadOptions::skip_bad_rows the reader instead drops such rows (a bad header still
// throws) and lists each one in CsvReadReport::skipped ("file:line: reason"); a row whose stamp is not
// after the last kept row is dropped, so the kept rows always have strictly increasing stamps.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perennial/sensor/measurements.hpp"

namespace perennial::sensor {

/// Exact header rows (the first non-comment line of each file). Lines starting with '#' are comments.
inline constexpr const char* kWheelSpeedsHeader =
    "stamp_s,front_left_mps,front_right_mps,rear_left_mps,rear_right_mps";
inline constexpr const char* kImuHeader = "stamp_s,gyro_x_radps,gyro_y_radps,gyro_z_radps";
inline constexpr const char* kGpsHeader =
    "stamp_s,latitude_deg,longitude_deg,altitude_m,sigma_east_m,sigma_north_m,sigma_up_m,quality";
inline constexpr const char* kTruePoseHeader = "stamp_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad";

struct CsvReadOptions {
  bool skip_bad_rows = false;  ///< drop bad rows (listed in the report) instead of throwing
};

struct CsvReadReport {
  std::size_t rows_read = 0;         ///< rows kept
  std::vector<std::string> skipped;  ///< "file:line: reason" for each dropped row
};

std::vector<WheelSpeeds> read_wheel_speeds_csv(const std::filesystem::path& file,
                                               const CsvReadOptions& options = {},
                                               CsvReadReport* report = nullptr);
std::vector<ImuSample> read_imu_csv(const std::filesystem::path& file, const CsvReadOptions& options = {},
                                    CsvReadReport* report = nullptr);
std::vector<GpsFix> read_gps_csv(const std::filesystem::path& file, const CsvReadOptions& options = {},
                                 CsvReadReport* report = nullptr);
std::vector<TruePose> read_true_pose_csv(const std::filesystem::path& file,
                                         const CsvReadOptions& options = {}, CsvReadReport* report = nullptr);

/// The same readers row by row, for a drive whose rows are not all held at once: the header is checked
/// when the stream is made, next() gives the next kept row (std::nullopt at the end), with the same checks,
/// errors and report.
template <typename T>
class CsvStream {
 public:
  explicit CsvStream(const std::filesystem::path& file, const CsvReadOptions& options = {});
  ~CsvStream();
  CsvStream(CsvStream&&) noexcept;
  CsvStream& operator=(CsvStream&&) noexcept;
  std::optional<T> next();
  [[nodiscard]] const CsvReadReport& report() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};
extern template class CsvStream<WheelSpeeds>;
extern template class CsvStream<ImuSample>;
extern template class CsvStream<GpsFix>;
extern template class CsvStream<TruePose>;

/// Writers (throw InputError if the file cannot be written). Stamps with microsecond resolution.
void write_wheel_speeds_csv(const std::filesystem::path& file, const std::vector<WheelSpeeds>& rows);
void write_imu_csv(const std::filesystem::path& file, const std::vector<ImuSample>& rows);
void write_gps_csv(const std::filesystem::path& file, const std::vector<GpsFix>& rows);
void write_true_pose_csv(const std::filesystem::path& file, const std::vector<TruePose>& rows);

}  // namespace perennial::sensor
