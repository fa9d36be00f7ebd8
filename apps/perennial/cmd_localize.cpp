// perennial localize --map MAP --dataset DAY --update none|all|masked --out RUN
#include <fmt/format.h>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/localization/drive.hpp"
#include "progress.hpp"

namespace perennial::cli {
namespace {

struct LocalizeArgs {
  std::string map_dir;
  std::string dataset;
  std::string out;
  std::string update = "masked";
  std::string initial_pose;
  localization::DriveOptions options;
};

/// "X,Y,YAW@T" -> the pose at time T.
filter::TimedPose parse_initial_pose(const std::string& text) {
  double x = 0, y = 0, yaw = 0, t = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf@%lf%c", &x, &y, &yaw, &t, &tail) != 4)
    throw OptionsError(fmt::format("--initial-pose '{}' is not X,Y,YAW@T (metres, radians, seconds)", text));
  return {t, Pose2{x, y, yaw}};
}

void run(LocalizeArgs& a) {
  a.options.localizer.update = localization::parse_update_mode(a.update);
  if (!a.initial_pose.empty()) a.options.initial_pose = parse_initial_pose(a.initial_pose);
  Progress progress(fmt::format("localize {} ({})", a.dataset, a.update));
  a.options.progress = [&](double f) { progress.update(f); };
  const localization::DriveResult r = localization::run_drive(a.map_dir, a.dataset, a.options);
  progress.done();
  localization::write_drive_outputs(a.out, r);
  const auto& s = r.summary;
  fmt::print("{}: {} scans, {} matches ({} accepted, {} rejected), {} map updates\n", s.day, s.scans,
             s.counters.matches, s.counters.accepted, s.counters.matches - s.counters.accepted,
             s.counters.map_updates);
  fmt::print("lateral error      mean {:+.3f} m  std {:.3f} m  min {:+.3f}  max {:+.3f}\n", s.lateral.mean,
             s.lateral.std, s.lateral.min, s.lateral.max);
  fmt::print("longitudinal error mean {:+.3f} m  std {:.3f} m  min {:+.3f}  max {:+.3f}\n",
             s.longitudinal.mean, s.longitudinal.std, s.longitudinal.min, s.longitudinal.max);
  fmt::print("max |error| {:.3f} m{}; {:.1f} s of drive in {:.2f} s ({:.0f}x real time); truth: {}\n",
             s.max_abs_error_m, s.diverged ? " (DIVERGED)" : "", s.drive_duration_s, s.processing_s,
             s.real_time_factor, s.truth_source);
  for (const auto& [stage, seconds] : s.stage_seconds) fmt::print("  {:<34} {:7.3f} s\n", stage, seconds);
  for (const auto& w : s.warnings) fmt::print("warning: {}\n", w);
  fmt::print("wrote {}/trajectory.tum, errors.csv, summary.yaml\n", a.out);
}

const RegisterCommand kRegister([](CLI::App& app) {
  auto args = std::make_shared<LocalizeArgs>();
  auto* cmd = app.add_subcommand(
      "localize", "Map-matching localization of one drive with a Kalman filter (paper section V)");
  cmd->add_option("--map", args->map_dir, "Map folder (updated in place unless --update none)")->required();
  cmd->add_option("--dataset", args->dataset, "Day folder (dataset.yaml + recordings)")->required();
  cmd->add_option("--out", args->out, "Run folder for trajectory.tum, errors.csv, summary.yaml")->required();
  cmd->add_option("--update", args->update, "Map update: none (case 1), all (case 2), masked (case 3)")
      ->check(CLI::IsMember({"none", "all", "masked"}))
      ->capture_default_str();
  cmd->add_option("--initial-pose", args->initial_pose,
                  "X,Y,YAW@T: start at time T in this pose (default: RTK filter)");
  auto& o = args->options.localizer;
  cmd->add_option("--alpha", o.alpha_masked, "Weight of fixed-mask cells in eq. 1 (masked mode)")
      ->capture_default_str();
  cmd->add_option("--poses", o.matcher.num_poses, "Random poses per match")->capture_default_str();
  cmd->add_option("--threshold", o.matcher.acceptance_threshold, "Matching index acceptance threshold")
      ->capture_default_str();
  cmd->add_option("--match-every-m", o.match_every_m, "Match after this distance [m]")->capture_default_str();
  cmd->add_option("--match-every-s", o.match_every_s, "... or this time [s]")->capture_default_str();
  cmd->add_option("--update-every-m", o.update_every_m, "Map update period [m] (paper: 5)")
      ->capture_default_str();
  cmd->add_option("--delta", o.map_update.delta, "Eq. 2 delta (paper: 6)")->capture_default_str();
  cmd->add_option("--max-points", o.max_points, "Occupancy vector points kept per match (0: all)")
      ->capture_default_str();
  cmd->add_option("--seed", o.seed, "Seed of the random poses")->capture_default_str();
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace perennial::cli
