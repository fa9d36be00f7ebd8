#pragma once
// A message recording (ROS bag, MCAP) localized as it is read: its odometry, IMU, GNSS and truth streams
// are decoded up front (load_drive_inputs() without the LiDAR: a recording's messages are read by topic),
// its revolutions read in time order by a reader thread and made into occupancy vectors at most
// kAhead scans ahead of the drive, none kept after its scan. The scans and the drive are those of the
// recording read up front, bit for bit; every revolution is still made (as up front), on the other core.
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "perennial/localization/day_inputs.hpp"
#include "perennial/localization/drive_source.hpp"
#include "perennial/localization/lidar_setup.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"

namespace perennial::localization {

class RecordingStream final : public DriveSource {
 public:
  static constexpr std::size_t kAhead = 8;

  /// `recording` must outlive the stream. Throws what load_drive_inputs() throws.
  RecordingStream(const sensor::recording::DriveRecording& recording, const LocalizerOptions& options,
                  const filter::GpsFusionOptions& ground_truth);
  ~RecordingStream() override;  // stops the reader
  RecordingStream(const RecordingStream&) = delete;
  RecordingStream& operator=(const RecordingStream&) = delete;

  /// The streams read up front (the map check and the truth's presence need them).
  [[nodiscard]] const DayInputs& inputs() const { return in_; }

  std::optional<double> next_scan() override;
  std::shared_ptr<const OccupancyVector> scan() override { return current_; }
  filter::OdometryIncrement odometry(double t0, double t1) override;
  [[nodiscard]] bool has_rtk() const override { return in_.rtk.has_value(); }
  std::optional<Pose2> rtk_at(double t) override;
  std::optional<Eigen::Matrix3d> rtk_covariance_at(double t) override;
  std::optional<Pose2> truth_at(double t) override;
  [[nodiscard]] double progress(double stamp) const override;
  [[nodiscard]] const std::filesystem::path& directory() const override { return in_.directory; }
  [[nodiscard]] const std::string& name() const override { return in_.name; }
  void finish(DriveSummary& summary) override;
  [[nodiscard]] Times times() const override;
  /// Occupancy vectors made and not yet taken (at most kAhead).
  [[nodiscard]] std::size_t queued() const;

 private:
  struct Stopped {};
  void read();

  const sensor::recording::DriveRecording& recording_;
  DayInputs in_;
  LidarSetup lidar_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<OccupancyVector> queue_;
  bool done_ = false, stop_ = false;
  std::exception_ptr error_;
  sensor::recording::LidarStats stats_;
  std::size_t backwards_ = 0;
  std::shared_ptr<const OccupancyVector> current_;
  std::size_t scans_ = 0;
  std::thread reader_;  // last: started once the rest is made
};

}  // namespace perennial::localization
