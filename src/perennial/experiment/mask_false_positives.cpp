#include "perennial/experiment/mask_false_positives.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>

#include "perennial/core/error.hpp"
#include "perennial/map/mask_evaluation.hpp"
#include "perennial/simulation/truth.hpp"

namespace perennial::experiment {

MaskCellBreakdown explain_mask(const map::TileStore& store, const simulation::World& world,
                               const std::vector<simulation::DayPlan>& days, double tolerance_m) {
  std::vector<Polygon> fixed;
  std::map<std::string, std::vector<Polygon>> by_kind;
  {
    std::set<std::string> fixed_ids;
    for (const auto& f : simulation::fixed_structure_footprints(world)) {
      fixed.push_back(f.polygon);
      fixed_ids.insert(f.id);
    }
    // Every height for the others: a canopy or a kerb is outside the 0.5-1.7 m band of the truth, yet a
    // cell can be marked on it (a low branch, a pose error); the kind says what it was.
    for (const auto& f : simulation::structure_footprints(world, -1e9, 1e9))
      if (!fixed_ids.count(f.id)) by_kind[f.kind].push_back(f.polygon);
  }
  std::vector<std::vector<Polygon>> cars(days.size());
  for (std::size_t d = 0; d < days.size(); ++d)
    for (const auto& f : simulation::parked_vehicle_footprints(days[d])) cars[d].push_back(f.polygon);
  const map::FootprintSet fixed_fp(fixed);
  std::vector<std::pair<std::string, map::FootprintSet>> kind_fp;
  for (const auto& [kind, polys] : by_kind) kind_fp.emplace_back(kind, map::FootprintSet(polys));
  std::vector<map::FootprintSet> car_fp;
  for (const auto& c : cars) car_fp.emplace_back(c);

  MaskCellBreakdown b;
  const map::TileGrid& grid = store.grid();
  const double tol = tolerance_m + 0.5 * std::sqrt(2.0) * grid.resolution();
  for (const map::TileKey& k : store.list()) {
    const auto tile = store.load(k);
    if (!tile || !tile->has_mask()) continue;
    const map::CellIndex first = grid.first_cell(k);
    for (int y = 0; y < tile->side; ++y)
      for (int x = 0; x < tile->side; ++x) {
        if (!tile->is_fixed({x, y})) continue;
        ++b.mask_cells;
        const Vec2 c = grid.cell_center({first.x + x, first.y + y});
        if (fixed_fp.near(c, tol)) {
          ++b.on_fixed;
          continue;
        }
        bool found = false;
        for (const auto& [kind, fp] : kind_fp)
          if (fp.near(c, tol)) {
            ++b.on_static[kind];
            found = true;
            break;
          }
        if (found) continue;
        std::size_t car_days = 0;
        for (const auto& fp : car_fp) car_days += fp.near(c, tol) ? 1 : 0;
        if (car_days == 0)
          ++b.nothing;
        else if (car_days == days.size())
          ++b.car_every_day;
        else
          ++b.car_some_days;
      }
  }
  return b;
}

std::vector<simulation::DayPlan> campaign_day_plans(const std::filesystem::path& campaign,
                                                    const simulation::World& world) {
  const std::filesystem::path manifest = campaign / "manifest.yaml";
  try {
    const YAML::Node m = YAML::LoadFile(manifest.string());
    const auto seed = m["seed"].as<std::uint64_t>();
    const auto schedule =
        simulation::make_schedule(m["days"].as<int>(), seed, m["first_date"].as<std::string>());
    std::vector<simulation::DayPlan> plans;
    for (const auto& s : schedule) plans.push_back(simulation::plan_day(world, s, seed));
    return plans;
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: {}", manifest.string(), e.what()));
  }
}

std::string describe(const MaskCellBreakdown& b) {
  std::string s = fmt::format("{} cells: {} on fixed structures (precision {:.3f})", b.mask_cells, b.on_fixed,
                              b.precision());
  for (const auto& [kind, n] : b.on_static) s += fmt::format(", {} {}", n, kind);
  s += fmt::format(", {} on a car parked every day, {} on cars some days, {} on nothing", b.car_every_day,
                   b.car_some_days, b.nothing);
  return s;
}

}  // namespace perennial::experiment
