#include "perennial/localization/drive.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>

#include "perennial/core/error.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"

namespace perennial::localization {
namespace {

Eigen::Isometry3d to_isometry(const sensor::Extrinsics& e) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(e.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(e.pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(e.roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(e.x, e.y, e.z);
  return T;
}

filter::Trajectory true_trajectory(const std::vector<sensor::TruePose>& rows) {
  std::vector<filter::TimedPose> poses;
  poses.reserve(rows.size());
  for (const auto& r : rows)
    if (poses.empty() || r.stamp > poses.back().stamp) poses.push_back({r.stamp, Pose2{r.x, r.y, r.yaw}});
  return filter::Trajectory(std::move(poses));
}

}  // namespace

DriveResult run_drive(const std::filesystem::path& map_dir, const std::filesystem::path& day_dir,
                      const DriveOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  const auto since_start = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count(); };
  options.localizer.validate();
  const sensor::DayDataset day = sensor::load_day_dataset(day_dir);
  const sensor::DayRecordings rec = sensor::load_day_recordings(day);
  if (rec.wheel_speeds.empty()) throw InputError(fmt::format("{}: no wheel speeds: cannot predict", day.files.wheel_speeds.string()));
  DriveResult result;
  DriveSummary& s = result.summary;
  s.day = day_dir.filename().string();
  s.update_mode = to_string(options.localizer.update);

  // Odometry (prediction) and the odometry+RTK filter (ground truth of a real drive, initial pose).
  const filter::OdometryResult odo = filter::integrate_odometry(rec.wheel_speeds, rec.imu, options.localizer.odometry);
  if (odo.steps.empty()) throw InputError(fmt::format("{}: odometry is empty", day.files.wheel_speeds.string()));
  const filter::Trajectory odom_trajectory(odo.poses);
  for (const auto& g : odo.report.wheel_gaps)
    s.warnings.push_back(fmt::format("wheel speeds: gap of {:.2f} s at t={:.3f}: integrated across", g.duration(), g.start));
  std::optional<filter::Trajectory> rtk;
  if (!rec.gps.empty()) {
    filter::GpsFusionOptions g = options.ground_truth;
    g.odometry = options.localizer.odometry;
    g.lever_arm_car = {day.gps_antenna_car_m.x, day.gps_antenna_car_m.y};
    try {
      rtk = filter::fuse_gps_odometry(rec.wheel_speeds, rec.imu, rec.gps, day.georeference(), g).trajectory;
    } catch (const InputError& e) {
      s.warnings.push_back(fmt::format("RTK filter unavailable: {}", e.what()));
    }
  }
  std::optional<filter::Trajectory> truth;
  if (!rec.true_pose.empty()) {
    truth = true_trajectory(rec.true_pose);
    s.truth_source = "simulator";
    if (rtk) {
      double sum = 0.0;
      std::size_t n = 0;
      for (std::size_t i = 0; i < rtk->size(); i += 10)
        if (const auto t = truth->at((*rtk)[i].stamp)) {
          sum += std::pow((*rtk)[i].pose.x - t->x, 2) + std::pow((*rtk)[i].pose.y - t->y, 2);
          ++n;
        }
      if (n > 0) s.ground_truth_rms_m = std::sqrt(sum / static_cast<double>(n));
    }
  } else if (rtk) {
    truth = rtk;
    s.truth_source = "rtk_filter";
  } else {
    s.truth_source = "none";
  }

  result.summary.stage_seconds.push_back({"recordings, odometry, RTK filter", since_start()});
  // The map, paged through the cache; a read-only run never writes tiles.
  map::TileStore store = map::TileStore::open(map_dir);
  map::TileCacheOptions cache_options = options.localizer.cache;
  cache_options.write_back = options.localizer.update != UpdateMode::kNone;
  map::TileCache cache(store, cache_options);

  sensor::Vlp16PcapReader reader(day.files.lidar_pcap);
  sensor::OccupancyVectorOptions ov = options.localizer.occupancy;
  ov.max_range_m = std::min(ov.max_range_m, day.sensors.lidar_max_range_m);
  if (ov.ego_max_x_m <= ov.ego_min_x_m) {  // drop returns from the car's own body (with 0.2 m of margin)
    ov.ego_min_x_m = -day.vehicle.rear_overhang_m - 0.2;
    ov.ego_max_x_m = day.vehicle.length_m - day.vehicle.rear_overhang_m + 0.2;
    ov.ego_half_width_m = 0.5 * day.vehicle.width_m + 0.2;
  }
  const sensor::OccupancyVectorBuilder builder(ov, to_isometry(day.T_car_lidar));
  const auto pose_at = [&](double t) { return *odom_trajectory.at(t, filter::Extrapolation::kClamp); };

  std::optional<Localizer> localizer;
  double previous_stamp = 0.0;
  const double t_begin = odo.steps.front().stamp0, t_end = odo.steps.back().stamp1;
  double last_progress = -1.0;
  using Clock = std::chrono::steady_clock;
  auto t_read = Clock::now();
  double reading_s = 0.0;
  while (auto revolution = reader.next()) {
    reading_s += std::chrono::duration<double>(Clock::now() - t_read).count();
    struct ReadClock {
      Clock::time_point& t;
      ~ReadClock() { t = Clock::now(); }
    } restart{t_read};
    if (revolution->points.empty()) continue;
    const double stamp = builder.reference_time(*revolution);
    if (stamp < t_begin || stamp > t_end) continue;  // no odometry to predict with
    if (!localizer) {
      Pose2 start;
      if (options.initial_pose) {
        start = options.initial_pose->pose;
        if (stamp < options.initial_pose->stamp) continue;  // scans before the given start are skipped
      } else if (rtk && rtk->at(stamp)) {
        start = *rtk->at(stamp);
      } else if (rtk) {
        continue;  // the RTK filter has not started yet: wait for it
      } else {
        throw InputError(fmt::format("{}: no GPS fix and no initial pose: localize needs one (--initial-pose)",
                                     day_dir.string()));
      }
      localizer.emplace(cache, options.localizer, start, stamp);
      previous_stamp = stamp;
    }
    if (stamp <= previous_stamp && localizer->counters().scans > 0) {
      ++s.scans_time_backwards;  // a sweep older than the previous one: skipped, the filter cannot go back
      continue;
    }
    localizer->predict(filter::increment_between(odo.steps, previous_stamp, stamp));
    previous_stamp = stamp;
    const ScanOutcome o = localizer->process(stamp, [&] { return builder.build(*revolution, pose_at); });
    ScanRecord r;
    r.stamp = o.stamp;
    r.estimate = o.estimate;
    r.index = o.index;
    r.matched = o.matched;
    r.accepted = o.accepted;
    r.map_updated = o.map_updated;
    if (truth) r.truth = truth->at(o.stamp);
    if (r.truth) r.error = evaluation::pose_error(r.estimate, *r.truth);
    result.records.push_back(r);
    if (options.progress) {
      const double f = (stamp - t_begin) / std::max(t_end - t_begin, 1e-9);
      if (f - last_progress >= 0.02) {
        options.progress(f);
        last_progress = f;
      }
    }
  }
  if (!localizer) throw InputError(fmt::format("{}: no LiDAR revolution overlaps the odometry", day.files.lidar_pcap.string()));
  const auto t_flush = Clock::now();
  cache.flush();  // atomic tile writes; a failure throws here with the file named
  s.stage_seconds.push_back({"read and decode pcap", reading_s});
  s.stage_seconds.push_back({"occupancy vectors", localizer->stage_times().occupancy_vector});
  s.stage_seconds.push_back({"sub-maps", localizer->stage_times().sub_map});
  s.stage_seconds.push_back({"matching", localizer->stage_times().matching});
  s.stage_seconds.push_back({"map update", localizer->stage_times().map_update});
  s.stage_seconds.push_back({"tile write-back", std::chrono::duration<double>(Clock::now() - t_flush).count()});

  // Summary.
  s.scans = result.records.size();
  s.counters = localizer->counters();
  s.pcap_packets_skipped = reader.stats().skipped();
  s.pcap_gaps = reader.stats().gaps;
  if (s.pcap_gaps > 0) s.warnings.push_back(fmt::format("lidar: {} packet gaps (sweeps cut there)", s.pcap_gaps));
  if (s.pcap_packets_skipped > 0) s.warnings.push_back(fmt::format("lidar: {} packets skipped", s.pcap_packets_skipped));
  if (s.scans_time_backwards > 0) s.warnings.push_back(fmt::format("lidar: {} sweeps older than the previous one skipped", s.scans_time_backwards));
  std::vector<double> lat, lon, yaw;
  for (const auto& r : result.records) {
    if (!r.truth) continue;
    lat.push_back(r.error.lateral);
    lon.push_back(r.error.longitudinal);
    yaw.push_back(r.error.yaw * 180.0 / M_PI);
    s.max_abs_error_m = std::max(s.max_abs_error_m, std::hypot(r.error.lateral, r.error.longitudinal));
  }
  s.lateral = evaluation::summarize(lat);
  s.longitudinal = evaluation::summarize(lon);
  s.yaw_deg = evaluation::summarize(yaw);
  s.diverged = s.max_abs_error_m > options.localizer.divergence_m;
  if (!result.records.empty()) s.drive_duration_s = result.records.back().stamp - result.records.front().stamp;
  s.processing_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  s.real_time_factor = s.processing_s > 0 ? s.drive_duration_s / s.processing_s : 0.0;
  return result;
}

}  // namespace perennial::localization
