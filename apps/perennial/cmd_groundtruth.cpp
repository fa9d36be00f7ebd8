// perennial groundtruth --dataset DRIVE [--out FILE.tum]: the odometry + RTK-GPS Kalman filter (paper
// section III-C), the ground truth of a real drive; on simulated days its error against the true pose. Any
// recorded drive: a day folder, a ROS bag, an MCAP file.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/evaluation/pose_error.hpp"
#include "perennial/evaluation/statistics.hpp"
#include "perennial/evaluation/tum.hpp"
#include "perennial/filter/gps_odometry_fusion.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"
#include "recording_options.hpp"

namespace perennial::cli {
namespace {

struct GroundTruthArgs {
  std::string dataset;
  std::string out;
  bool any_fix = false;
  RecordingArgs recording;
};

void run(const GroundTruthArgs& a) {
  namespace rec = sensor::recording;
  const bool messages = rec::is_message_recording(a.dataset);
  if (!messages) refuse_recording_options(a.recording, a.dataset, "day folder");
  const rec::DriveRecording drive = rec::open_drive_recording(a.dataset, a.recording.resolved());
  const sensor::DayRecordings& s = drive.streams;
  filter::GpsFusionOptions o;
  o.rtk_only = !a.any_fix;
  o.lever_arm_car = {drive.gps_antenna_car_m.x, drive.gps_antenna_car_m.y};
  if (s.gps.empty())
    throw InputError(fmt::format("{}: no GNSS fix: nothing to fuse the odometry with", a.dataset));
  if (o.rtk_only && std::none_of(s.gps.begin(), s.gps.end(), [](const sensor::GpsFix& f) {
        return f.quality == sensor::GpsFix::Quality::kRtkFixed ||
               f.quality == sensor::GpsFix::Quality::kRtkFloat;
      }))
    throw InputError(
        fmt::format("{}: none of the {} GNSS fixes is RTK (fixed or float): give --any-fix to fuse "
                    "single/SBAS fixes by their "
                    "covariance",
                    a.dataset, s.gps.size()));
  const filter::GpsFusionResult r =
      filter::fuse_gps_odometry(s.wheel_speeds, s.imu, s.gps, drive.georeference(), o);
  if (r.trajectory.empty()) throw InputError(fmt::format("{}: the filter gave no pose", a.dataset));
  const std::string out =
      !a.out.empty() ? a.out
      : messages     ? (std::filesystem::path(a.dataset).replace_extension(".groundtruth.tum")).string()
                     : (std::filesystem::path(a.dataset) / "groundtruth.tum").string();
  evaluation::write_tum_file(out, r.trajectory.poses());
  const auto& rep = r.report;
  fmt::print("{} ({}): {} GPS fixes, {} used, {} rejected (quality), {} rejected (gate), {} dropouts\n",
             a.dataset, drive.format, rep.fixes_total, rep.fixes_used, rep.fixes_rejected_quality,
             rep.fixes_rejected_gate, rep.dropouts.size());
  for (const auto& d : rep.dropouts)
    fmt::print("  GPS dropout {:.1f} s from t={:.3f}\n", d.duration(), d.start);
  for (const auto& w : drive.warnings) fmt::print("warning: {}\n", w);
  for (const auto& w : filter::gps_fusion_warnings(rep)) fmt::print("warning: {}\n", w);
  fmt::print("odometry scale {:.5f}, gyro bias {:.2e} rad/s (estimated)\n", r.final_speed_scale,
             r.final_gyro_bias);

  // The fused path against the fixes (the antennas) and against the odometry alone.
  const Georeference geo = drive.georeference();
  std::vector<double> to_fix;
  for (const sensor::GpsFix& f : s.gps) {
    if (f.quality == sensor::GpsFix::Quality::kNone) continue;
    const auto p = r.trajectory.at(f.stamp);
    if (!p) continue;
    const EnuPoint e = geo.to_local({f.latitude_deg, f.longitude_deg, f.altitude_m});
    const double c = std::cos(p->yaw), sn = std::sin(p->yaw);  // antenna = car origin + R * lever arm
    to_fix.push_back(std::hypot(p->x + c * o.lever_arm_car.x - sn * o.lever_arm_car.y - e.east,
                                p->y + sn * o.lever_arm_car.x + c * o.lever_arm_car.y - e.north));
  }
  const filter::Trajectory& fused = r.trajectory;
  const auto& fp = fused.poses();
  double length = 0.0;
  for (std::size_t i = 1; i < fp.size(); ++i)
    length += std::hypot(fp[i].pose.x - fp[i - 1].pose.x, fp[i].pose.y - fp[i - 1].pose.y);
  const double fused_return =
      std::hypot(fp.back().pose.x - fp.front().pose.x, fp.back().pose.y - fp.front().pose.y);
  const auto fix = evaluation::summarize(to_fix);
  fmt::print("fused vs GNSS fixes ({}): mean {:.3f} m, rms {:.3f} m, max {:.3f} m\n", fix.count, fix.mean,
             fix.rms, fix.max);
  // The odometry alone, rigidly aligned on the fused path (best rotation and translation, least squares):
  // what the fixes corrected, whatever the start heading. Its return to start needs no alignment.
  const filter::OdometryResult odo = filter::integrate_odometry(s.wheel_speeds, s.imu, o.odometry);
  const filter::Trajectory odom(odo.poses);
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;  // (odometry, fused)
  for (const auto& p : fp)
    if (const auto q = odom.at(p.stamp)) pairs.push_back({{q->x, q->y}, {p.pose.x, p.pose.y}});
  const auto fix_ends = [&] {
    std::optional<EnuPoint> first, last;
    for (const sensor::GpsFix& f : s.gps) {
      if (f.quality == sensor::GpsFix::Quality::kNone) continue;
      const EnuPoint e = geo.to_local({f.latitude_deg, f.longitude_deg, f.altitude_m});
      if (!first) first = e;
      last = e;
    }
    return first ? std::hypot(last->east - first->east, last->north - first->north) : 0.0;
  };
  if (pairs.size() >= 2) {
    Eigen::Vector2d mq = Eigen::Vector2d::Zero(), mp = Eigen::Vector2d::Zero();
    for (const auto& [q, p] : pairs) mq += q, mp += p;
    mq /= static_cast<double>(pairs.size());
    mp /= static_cast<double>(pairs.size());
    double sc = 0.0, ss = 0.0;  // the 2D Procrustes rotation
    for (const auto& [q, p] : pairs) {
      const Eigen::Vector2d u = q - mq, v = p - mp;
      sc += u.dot(v);
      ss += u.x() * v.y() - u.y() * v.x();
    }
    const Eigen::Rotation2Dd R(std::atan2(ss, sc));
    std::vector<double> d;
    for (const auto& [q, p] : pairs) d.push_back((R * (q - mq) + mp - p).norm());
    const auto e = evaluation::summarize(d);
    const auto& oq = odo.poses;
    fmt::print("odometry alone vs fused (rigidly aligned): rms {:.3f} m, max {:.3f} m\n", e.rms, e.max);
    fmt::print(
        "path {:.1f} m over {:.1f} s; end to start: fused {:.3f} m, odometry alone {:.3f} m, GNSS fixes "
        "{:.3f} m\n",
        length, fp.back().stamp - fp.front().stamp, fused_return,
        std::hypot(oq.back().pose.x - oq.front().pose.x, oq.back().pose.y - oq.front().pose.y), fix_ends());
  }
  if (!s.true_pose.empty()) {
    std::vector<filter::TimedPose> truth;
    for (const auto& p : s.true_pose)
      if (truth.empty() || p.stamp > truth.back().stamp) truth.push_back({p.stamp, Pose2{p.x, p.y, p.yaw}});
    const auto e = evaluation::compare_to_truth(r.trajectory, filter::Trajectory(std::move(truth)));
    const auto lat = evaluation::summarize(e.lateral()), lon = evaluation::summarize(e.longitudinal());
    fmt::print(
        "error vs simulator truth: lateral mean {:+.4f} std {:.4f} max|{:.4f}| m, longitudinal mean {:+.4f} "
        "std {:.4f} max|{:.4f}| m\n",
        lat.mean, lat.std, std::max(std::abs(lat.min), std::abs(lat.max)), lon.mean, lon.std,
        std::max(std::abs(lon.min), std::abs(lon.max)));
  }
  fmt::print("wrote {} ({} poses)\n", out, r.trajectory.size());
}

const RegisterCommand kRegisterGroundtruth([](CLI::App& app) {
  auto args = std::make_shared<GroundTruthArgs>();
  auto* cmd =
      app.add_subcommand("groundtruth", "Odometry + RTK-GPS Kalman filter of a drive (its ground truth)");
  cmd->add_option("--dataset", args->dataset,
                  "Day folder (dataset.yaml), ROS 1 bag (.bag) or ROS 2 bag (.db3, .mcap, rosbag2 folder)")
      ->required();
  cmd->add_option("--out", args->out,
                  "TUM trajectory to write (default DAY/groundtruth.tum, BAG.groundtruth.tum)");
  cmd->add_flag("--any-fix", args->any_fix,
                "Fuse every fix that has a covariance (single, SBAS), not only RTK fixed/float ones");
  add_topic_options(cmd, args->recording);
  add_calibration_options(cmd, args->recording);
  add_origin_option(cmd, args->recording);
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace perennial::cli
