// perennial world generate --seed S --out world.yaml [--shape any|rectangle|L]: a generated parking lot.
#include <fmt/format.h>

#include <filesystem>

#include "command_registry.hpp"
#include "perennial/simulation/route.hpp"
#include "perennial/simulation/world_generator.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::cli {
namespace {

struct WorldArgs {
  std::uint64_t seed = 1;
  std::string out;
  simulation::WorldGeneratorOptions generator;
};

void run_generate(const WorldArgs& a) {
  const simulation::World w = simulation::generate_world(a.seed, a.generator);
  const std::filesystem::path out(a.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  simulation::write_world_yaml(w, out);
  simulation::read_world_yaml(out);  // what was written reads back and passes the reader's checks
  std::size_t fixed = 0;
  for (const auto& s : w.structures) fixed += s.fixed ? 1 : 0;
  fmt::print("wrote {}: {}; {} structures ({} fixed), route {:.0f} m with {} stops\n", out.string(), w.name,
             w.structures.size(), fixed, simulation::build_nominal_path(w.route).length(),
             w.route.stops.size());
}

const RegisterCommand kRegisterWorld([](CLI::App& app) {
  auto* world = app.add_subcommand("world", "Parking-lot worlds (docs/world-format.md)");
  world->require_subcommand(1);
  auto args = std::make_shared<WorldArgs>();
  auto* gen = world->add_subcommand(
      "generate", "Write a plausible parking lot drawn from a seed (ranges: docs/world-format.md)");
  gen->add_option("--seed", args->seed, "Seed of the lot (same seed, same file)")
      ->check(non_negative_integer())
      ->capture_default_str();
  gen->add_option("--out", args->out, "World YAML file to write")->required();
  gen->add_option("--shape", args->generator.shape, "rectangle, L, or any (L with probability 0.5)")
      ->check(CLI::IsMember({"any", "rectangle", "L"}))
      ->capture_default_str();
  gen->callback([args] { run_generate(*args); });
});

}  // namespace
}  // namespace perennial::cli
