// perennial groundtruth --dataset DAY [--out FILE.tum]: the odometry + RTK-GPS Kalman filter (paper
// section III-C), the ground truth of a real drive; on simulated days its error against the true pose.
#include <fmt/format.h>

#include <cmath>

#include "command_registry.hpp"
#include "perennial/evaluation/pose_error.hpp"
#include "perennial/evaluation/statistics.hpp"
#include "perennial/evaluation/tum.hpp"
#include "perennial/filter/gps_odometry_fusion.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"

namespace perennial::cli {
namespace {

struct GroundTruthArgs {
  std::string dataset;
  std::string out;
};

void run(const GroundTruthArgs& a) {
  const sensor::DayDataset day = sensor::load_day_dataset(a.dataset);
  const sensor::DayRecordings rec = sensor::load_day_recordings(day);
  filter::GpsFusionOptions o;
  o.lever_arm_car = {day.gps_antenna_car_m.x, day.gps_antenna_car_m.y};
  const filter::GpsFusionResult r =
      filter::fuse_gps_odometry(rec.wheel_speeds, rec.imu, rec.gps, day.georeference(), o);
  const std::string out =
      a.out.empty() ? (std::filesystem::path(a.dataset) / "groundtruth.tum").string() : a.out;
  evaluation::write_tum_file(out, r.trajectory.poses());
  const auto& rep = r.report;
  fmt::print("{}: {} GPS fixes, {} used, {} rejected (quality), {} rejected (gate), {} dropouts\n", a.dataset,
             rep.fixes_total, rep.fixes_used, rep.fixes_rejected_quality, rep.fixes_rejected_gate,
             rep.dropouts.size());
  for (const auto& d : rep.dropouts)
    fmt::print("  GPS dropout {:.1f} s from t={:.3f}\n", d.duration(), d.start);
  fmt::print("odometry scale {:.5f}, gyro bias {:.2e} rad/s (estimated)\n", r.final_speed_scale,
             r.final_gyro_bias);
  if (!rec.true_pose.empty()) {
    std::vector<filter::TimedPose> truth;
    for (const auto& p : rec.true_pose)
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

const RegisterCommand kRegister([](CLI::App& app) {
  auto args = std::make_shared<GroundTruthArgs>();
  auto* cmd =
      app.add_subcommand("groundtruth", "Odometry + RTK-GPS Kalman filter of a drive (its ground truth)");
  cmd->add_option("--dataset", args->dataset, "Day folder (dataset.yaml + recordings)")->required();
  cmd->add_option("--out", args->out, "TUM trajectory to write (default DAY/groundtruth.tum)");
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace perennial::cli
