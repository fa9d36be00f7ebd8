#pragma once
// A day folder read as its drive goes, for one localization (localize): the pcap a sweep at a time, the
// CSV rows as time advances, the odometry, the RTK filter and the truth integrated alongside, each kept
// only as far back as a scan still needs. A first pass over the CSVs (in bounded memory as well) runs the
// RTK filter once, so that before anything is written it is known whether the filter starts, what it
// warns of, and whether the drive crosses the map. The scans, poses and errors are those of the day read
// up front (DayInputs), bit for bit.
#include <deque>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "perennial/filter/gps_fusion_stream.hpp"
#include "perennial/filter/trajectory_window.hpp"
#include "perennial/localization/drive_source.hpp"
#include "perennial/localization/lidar_setup.hpp"
#include "perennial/localization/localizer_options.hpp"
#include "perennial/localization/odometry_feed.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_stream.hpp"

namespace perennial::localization {

class DayStream final : public DriveSource {
 public:
  /// Opens the day and makes the first pass. Throws InputError naming the file on unreadable input, and
  /// when the drive does not belong to the map (check_drive_belongs_to_map()'s errors).
  DayStream(const std::filesystem::path& day_dir, const LocalizerOptions& options,
            const filter::GpsFusionOptions& ground_truth, const map::TileStore& store);

  std::optional<double> next_scan() override;
  std::shared_ptr<const OccupancyVector> scan() override;
  filter::OdometryIncrement odometry(double t0, double t1) override;
  [[nodiscard]] bool has_rtk() const override { return rtk_available_; }
  std::optional<Pose2> rtk_at(double t) override;
  std::optional<Eigen::Matrix3d> rtk_covariance_at(double t) override;
  std::optional<Pose2> truth_at(double t) override;
  [[nodiscard]] double progress(double stamp) const override;
  [[nodiscard]] const std::filesystem::path& directory() const override { return day_.directory; }
  [[nodiscard]] const std::string& name() const override { return name_; }
  void finish(DriveSummary& summary) override;
  [[nodiscard]] Times times() const override { return times_; }

  /// What is held now, for checks that the memory does not grow with the drive.
  struct Held {
    std::size_t odometry_steps = 0, odometry_poses = 0, rtk_poses = 0, truth_poses = 0, packets = 0;
  };
  [[nodiscard]] Held held() const;

 private:
  void first_pass(const LocalizerOptions& options, const map::TileStore& store);
  /// Reads the odometry (and the RTK filter on it) until its poses cover t, or to the end.
  void advance_odometry(double t);
  void advance_truth(double t);
  void take(const OdometryFeed::Chunk& chunk);
  void resolve_rms();
  void close_odometry();
  void forget();

  sensor::DayDataset day_;
  std::string name_;
  LocalizerOptions options_;
  filter::GpsFusionOptions fusion_options_;
  Georeference georeference_;
  LidarSetup lidar_;
  std::vector<sensor::GpsFix> gps_;  // the first pass's (1 Hz); then the filter's
  bool has_truth_file_ = false;      // a true_pose.csv with rows
  bool rtk_available_ = false;
  std::vector<std::string> gps_warnings_;
  std::vector<filter::TimeGap> wheel_gaps_;

  // The drive as it is read.
  std::unique_ptr<OdometryFeed> feed_;
  OdometryFeed::Chunk chunk_;
  std::vector<filter::OdometryStep> steps_;  // from the last scan's stamp on
  std::size_t steps_done_ = 0;               // steps_[0, steps_done_) no longer needed
  filter::TrajectoryWindow odometry_;
  double t_begin_ = 0.0, t_end_ = 0.0;
  std::unique_ptr<filter::GpsFusionStream> fusion_;
  filter::TrajectoryWindow rtk_;
  std::size_t rtk_poses_ = 0;
  std::unique_ptr<sensor::CsvStream<sensor::TruePose>> truth_csv_;
  filter::TrajectoryWindow truth_;
  std::deque<filter::TimedPose> rms_pending_;  // every 10th RTK pose, waiting for the truth to reach it
  double rms_sum_ = 0.0;
  std::size_t rms_n_ = 0;
  double rms_floor_ = -std::numeric_limits<double>::infinity();

  std::unique_ptr<sensor::Vlp16PcapStream> pcap_;
  double previous_ = -std::numeric_limits<double>::infinity();  // last kept revolution's stamp
  double steps_floor_ = -std::numeric_limits<double>::infinity();
  // Every later query of the RTK filter and the truth is at or after scan_floor_, of the odometry poses
  // at or after odometry_floor_ (packets come in time order: a later sweep starts after this one).
  double scan_floor_ = -std::numeric_limits<double>::infinity();
  double odometry_floor_ = -std::numeric_limits<double>::infinity();
  bool odometry_closed_ = false;
  std::size_t scans_ = 0, scans_time_backwards_ = 0;
  Times times_;
};

}  // namespace perennial::localization
