// perennial evaluate: benchmark metrics of a result.
//   relations TRAJECTORY RELATIONS  the Freiburg relation metric (mean +- std of translation and rotation)
//   map MAP --campaign DIR --day N  a built map against the simulator's true footprints
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>
#include <optional>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/evaluation/relations.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/mapping/build_map.hpp"
#include "perennial/mapping/map_truth.hpp"
#include "perennial/simulation/day_plan.hpp"
#include "perennial/simulation/truth.hpp"
#include "perennial/simulation/world_io.hpp"

namespace {

struct EvaluateArgs {
  std::string trajectory, relations;
  double max_gap_s = 0.5;
  std::string map, campaign, reference;
  int day = 1;
  perennial::mapping::MapTruthOptions truth;
};

void run_relations(const EvaluateArgs& a) {
  namespace ev = perennial::evaluation;
  const perennial::filter::Trajectory t = perennial::mapping::read_pose_file(a.trajectory);
  const std::vector<ev::Relation> rel = ev::read_relations_file(a.relations);
  ev::RelationOptions o;
  o.max_interpolation_gap_s = a.max_gap_s;
  const ev::RelationEvaluation e = ev::evaluate_relations(t, rel, o);
  fmt::print("relations: {} used of {} ({} unusable, {} ends interpolated)\n", e.used, rel.size(), e.unusable,
             e.interpolated_poses);
  fmt::print("translational error: {:.4f} +- {:.4f} m\n", e.translation_m.mean, e.translation_m.std);
  fmt::print("rotational error: {:.4f} +- {:.4f} deg\n", e.rotation_deg.mean, e.rotation_deg.std);
  if (e.used == 0)
    throw perennial::InputError("no relation could be evaluated (stamps do not match the trajectory)");
}

std::vector<perennial::Polygon> polygons(const std::vector<perennial::simulation::Footprint>& f) {
  std::vector<perennial::Polygon> out;
  for (const auto& x : f) out.push_back(x.polygon);
  return out;
}

void run_map(const EvaluateArgs& a) {
  namespace sim = perennial::simulation;
  const std::filesystem::path dir(a.campaign);
  const std::filesystem::path manifest_file = dir / "manifest.yaml";
  if (!std::filesystem::exists(manifest_file))
    throw perennial::InputError(
        fmt::format("{}: no manifest.yaml (not a simulated campaign folder)", a.campaign));
  const YAML::Node manifest = YAML::LoadFile(manifest_file.string());
  const auto seed = manifest["seed"].as<std::uint64_t>();
  const int days = manifest["days"].as<int>();
  if (a.day < 1 || a.day > days)
    throw perennial::OptionsError(fmt::format("--day {}: the campaign has {} days", a.day, days));
  std::string first_date = "2021-04-06";
  if (manifest["day_list"] && manifest["day_list"].size() > 0)
    first_date = manifest["day_list"][0]["local_time"].as<std::string>().substr(0, 10);
  const sim::World world = sim::read_world_yaml(dir / manifest["world"].as<std::string>());
  const std::vector<sim::DaySchedule> schedule = sim::make_schedule(days, seed, first_date);
  const sim::DayPlan plan = sim::plan_day(world, schedule[static_cast<std::size_t>(a.day - 1)], seed);
  const perennial::map::TileStore store = perennial::map::TileStore::open(a.map);
  std::optional<perennial::map::TileStore> reference;
  if (!a.reference.empty()) reference = perennial::map::TileStore::open(a.reference);
  const auto r = perennial::mapping::check_map_against_truth(
      store, polygons(sim::fixed_structure_footprints(world)), polygons(sim::structure_footprints(world)),
      polygons(sim::parked_vehicle_footprints(plan)), a.truth, reference ? &*reference : nullptr);
  fmt::print("day {}: {} parked vehicles; occupied = value > {}, tolerance {:.2f} m\n", a.day,
             plan.parked.size(), a.truth.occupied_above, a.truth.tolerance_m);
  fmt::print(
      "fixed-structure outline cells observed: {}; occupied {} (recall {:.2f} %), occupied within one cell "
      "{} "
      "({:.2f} %)\n",
      r.structure_cells, r.structure_occupied, 100.0 * r.recall(), r.structure_occupied_near,
      100.0 * r.recall_near());
  if (reference)
    fmt::print(
        "fixed-structure outline cells observable (a band beam ended within one cell at the true poses, "
        "{}): {}; occupied {} (recall {:.2f} %), occupied within one cell {} ({:.2f} %)\n",
        a.reference, r.observable_cells, r.observable_occupied, 100.0 * r.observable_recall(),
        r.observable_occupied_near, 100.0 * r.observable_recall_near());
  fmt::print("occupied cells: {}; on structures {}, on parked vehicles {}, neither {} ({:.2f} %)\n",
             r.occupied_cells, r.occupied_structure, r.occupied_parked, r.occupied_other,
             100.0 * r.spurious_share());
}

const perennial::cli::RegisterCommand kRegisterEvaluate([](CLI::App& app) {
  auto args = std::make_shared<EvaluateArgs>();
  CLI::App* cmd = app.add_subcommand("evaluate", "Benchmark metrics of trajectories and maps");
  cmd->require_subcommand(1);
  CLI::App* rel =
      cmd->add_subcommand("relations", "Freiburg relation metric of a trajectory (TUM or t x y theta)");
  rel->add_option("TRAJECTORY", args->trajectory, "Estimated poses (TUM or `t x y theta`)")->required();
  rel->add_option("RELATIONS", args->relations, "Reference relations (`t1 t2 x y z roll pitch yaw`)")
      ->required();
  rel->add_option("--max-gap", args->max_gap_s,
                  "Interpolate a relation end only between poses this close [s]")
      ->capture_default_str();
  rel->callback([args] { run_relations(*args); });
  CLI::App* m = cmd->add_subcommand("map", "A built map against a simulated campaign's true footprints");
  m->add_option("MAP,--map", args->map, "Map folder")->required();
  m->add_option("--campaign", args->campaign, "Campaign folder of `perennial simulate` (manifest.yaml)")
      ->required();
  m->add_option("--day", args->day, "Day whose parked vehicles count as expected")->capture_default_str();
  m->add_option("--reference", args->reference,
                "The day's map at its true poses (build-map --poses): recall also over the outline cells "
                "it saw")
      ->check(CLI::ExistingDirectory);
  m->add_option("--occupied-above", args->truth.occupied_above, "Occupied = cell value above this")
      ->capture_default_str();
  m->add_option("--tolerance", args->truth.tolerance_m,
                "Occupied cells within this of a footprint belong to it [m]")
      ->capture_default_str();
  m->callback([args] { run_map(*args); });
});

}  // namespace
