#include "perennial/localization/recording_stream.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "perennial/core/error.hpp"
#include "perennial/localization/drive.hpp"
#include "perennial/localization/lidar_setup.hpp"

namespace perennial::localization {
namespace {

DecodeOptions without_lidar() {
  DecodeOptions d;
  d.read_lidar = false;
  return d;
}

}  // namespace

RecordingStream::RecordingStream(const sensor::recording::DriveRecording& recording,
                                 const LocalizerOptions& options,
                                 const filter::GpsFusionOptions& ground_truth)
    : recording_(recording),
      in_(load_drive_inputs(recording, options, ground_truth, without_lidar())),
      lidar_(lidar_setup(options, recording.sensors.lidar_max_range_m, recording.vehicle,
                         recording.T_car_lidar, true)),
      reader_([this] { read(); }) {}

RecordingStream::~RecordingStream() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  reader_.join();
}

// The reader thread: load_drive_inputs()'s making of the scans, handed over one by one.
void RecordingStream::read() {
  try {
    const filter::Trajectory& odometry = *in_.odometry_poses;
    const double t_begin = in_.odometry.front().stamp0, t_end = in_.odometry.back().stamp1;
    const auto pose_at = [&](double t) { return *odometry.at(t, filter::Extrapolation::kClamp); };
    double previous = -std::numeric_limits<double>::infinity();
    sensor::recording::LidarStats stats;
    recording_.read_revolutions(
        lidar_.pcap,
        [&](sensor::LidarRevolution&& revolution) {
          const double stamp = lidar_.builder.reference_time(revolution);
          if (revolution.points.empty() && revolution.returns == 0) return;  // nothing decoded
          if (stamp < t_begin || stamp > t_end) return;                      // no odometry
          if (previous >= stamp) {
            ++backwards_;  // read by the drive only once done_ is seen, under the mutex
            return;
          }
          previous = stamp;
          OccupancyVector v = lidar_.builder.build(revolution, pose_at);
          std::unique_lock<std::mutex> lock(mutex_);
          changed_.wait(lock, [&] { return stop_ || queue_.size() < kAhead; });
          if (stop_) throw Stopped{};
          queue_.push_back(std::move(v));
          changed_.notify_all();
        },
        &stats);
    const std::lock_guard<std::mutex> lock(mutex_);
    stats_ = stats;
    done_ = true;
  } catch (const Stopped&) {
    return;
  } catch (...) {
    const std::lock_guard<std::mutex> lock(mutex_);
    error_ = std::current_exception();
    done_ = true;
  }
  changed_.notify_all();
}

std::optional<double> RecordingStream::next_scan() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !queue_.empty() || done_; });
  if (queue_.empty()) {
    current_.reset();
    if (error_) std::rethrow_exception(error_);
    if (scans_ == 0)
      throw InputError(fmt::format("{}: no LiDAR revolution overlaps the odometry", in_.directory.string()));
    return std::nullopt;
  }
  current_ = std::make_shared<const OccupancyVector>(std::move(queue_.front()));
  queue_.pop_front();
  changed_.notify_all();
  ++scans_;
  return current_->stamp;
}

std::size_t RecordingStream::queued() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

filter::OdometryIncrement RecordingStream::odometry(double t0, double t1) {
  return filter::increment_between(in_.odometry, t0, t1);
}

std::optional<Pose2> RecordingStream::rtk_at(double t) { return in_.rtk ? in_.rtk->at(t) : std::nullopt; }

std::optional<Eigen::Matrix3d> RecordingStream::rtk_covariance_at(double t) {
  return in_.rtk ? in_.rtk->covariance_at(t) : std::nullopt;
}

std::optional<Pose2> RecordingStream::truth_at(double t) {
  return in_.truth ? in_.truth->at(t) : std::nullopt;
}

double RecordingStream::progress(double stamp) const {
  const double t_begin = in_.odometry.front().stamp0, t_end = in_.odometry.back().stamp1;
  return std::clamp((stamp - t_begin) / std::max(t_end - t_begin, 1e-9), 0.0, 1.0);
}

void RecordingStream::finish(DriveSummary& s) {
  const std::lock_guard<std::mutex> lock(mutex_);  // done_: the reader's counters are final
  s.day = in_.name;
  s.truth_source = in_.truth_source;
  s.ground_truth_rms_m = in_.rtk_rms_vs_truth_m;
  s.warnings = in_.warnings;
  // load_drive_inputs()'s LiDAR warnings, in its order.
  if (!stats_.per_point_time)
    s.warnings.push_back("lidar: the point clouds have no per-point time: no motion compensation");
  s.pcap_packets_skipped = stats_.packets_skipped;
  s.pcap_gaps = stats_.gaps;
  s.scans_time_backwards = backwards_;
  add_lidar_warnings(s.warnings, s.pcap_gaps, s.pcap_packets_skipped, s.scans_time_backwards);
}

DriveSource::Times RecordingStream::times() const {
  return {in_.read_seconds, 0.0, in_.read_seconds, in_.read_cpu_seconds};
}

}  // namespace perennial::localization
