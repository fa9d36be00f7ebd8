// perennial experiment [--days 23] [--seed S] [--world FILE] [--cases 1,2,3,4] [--out DIR]
#include <fmt/format.h>

#include <iostream>

#include "command_registry.hpp"
#include "perennial/experiment/experiment.hpp"

namespace perennial::cli {
namespace {

void run(experiment::ExperimentOptions& o, const std::string& world) {
  if (!world.empty()) o.world = world;
  o.command_line = command_line();
  o.log = [](const std::string& line) { std::cerr << line << std::endl; };
  const experiment::ExperimentResult r = experiment::run_experiment(o);
  fmt::print("\n{:>4} {:>4} {:>6} {:>8} {:>8} {:>8} {:>8} {:>8} {:>9}\n", "case", "day", "occ", "lat_mean",
             "lat_std", "lon_mean", "lon_std", "max|e|", "diverged");
  for (const auto& row : r.rows) {
    const auto& s = row.summary;
    fmt::print("{:>4} {:>4} {:>5.0f}% {:>+8.3f} {:>8.3f} {:>+8.3f} {:>8.3f} {:>8.3f} {:>9}\n", row.case_id,
               row.day, 100.0 * row.occupancy, s.lateral.mean, s.lateral.std, s.longitudinal.mean,
               s.longitudinal.std, s.max_abs_error_m, s.diverged ? "yes" : "no");
  }
  fmt::print("\n");
  for (const auto& f : r.findings) fmt::print("- {}\n", f);
  fmt::print("\ntime taken:\n");
  for (const auto& s : r.stages) fmt::print("  {:<46} {:7.1f} s\n", s.stage, s.seconds);
  fmt::print("\nwrote {}\n      {}\n", r.summary_csv.string(), r.report_html.string());
}

const RegisterCommand kRegisterExperiment([](CLI::App& app) {
  auto o = std::make_shared<experiment::ExperimentOptions>();
  auto world = std::make_shared<std::string>();
  auto* cmd = app.add_subcommand(
      "experiment",
      "The paper's experiment: simulate the days, build the day-1 map, localize every day in "
      "the three cases of the paper and case 4 (learned mask), write summary.csv and report/index.html");
  cmd->add_option("--days", o->days, "Days of the campaign")->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of the simulated campaign")
      ->check(perennial::cli::non_negative_integer())
      ->capture_default_str();
  cmd->add_option("--world", *world, "World YAML (docs/world-format.md); default the built-in lot");
  cmd->add_option("--cases", o->cases,
                  "Cases to run (1 no update, 2 update, 3 update with mask, 4 update with learned mask)")
      ->delimiter(',')
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->capture_default_str();
  cmd->add_option("--threads", o->threads, "Parallel work")->capture_default_str();
  cmd->add_option("--route-length", o->route_length_m,
                  "Drive only the first N metres of the route (0 = all)");
  cmd->add_option("--map-poses", o->map_poses,
                  "Day-1 map from the chain relaxed on RTK (chain) or true poses (truth)")
      ->check(CLI::IsMember({"chain", "truth"}))
      ->capture_default_str();
  cmd->add_flag("!--no-reuse", o->reuse_simulation, "Simulate again even if the days on disk match");
  cmd->callback([o, world] { run(*o, *world); });
});

}  // namespace
}  // namespace perennial::cli
