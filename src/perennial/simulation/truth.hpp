#pragma once
// Ground truth for evaluating maps: the 2D footprints of the fixed structures (the true fixed-structure
// mask) and of the vehicles parked on a given day, in the local ENU frame [m].
#include <string>
#include <vector>

#include "perennial/core/pose2.hpp"
#include "perennial/simulation/day_plan.hpp"
#include "perennial/simulation/world.hpp"

namespace perennial::simulation {

/// A footprint: a convex polygon (counter-clockwise ring, not closed) or a circle.
struct Footprint {
  std::string id;     ///< structure id or parking-space id
  std::string kind;   ///< structure kind ("building", "tree_trunk", ...) or "car" / "van"
  bool circle = false;
  Vec2 center;        ///< circles
  double radius = 0.0;
  std::vector<Vec2> polygon;  ///< boxes (also a 16-gon for circles, for code that wants polygons)
  [[nodiscard]] bool contains(Vec2 p) const;
};

/// Footprints of the shapes of the fixed structures that reach into the height band [z_min, z_max]
/// (default: the paper's occupancy band 0.5-1.7 m; a street light's lamp head is not part of its mask).
std::vector<Footprint> fixed_structure_footprints(const World& world, double z_min = 0.5, double z_max = 1.7);
/// The same for every structure, fixed or not.
std::vector<Footprint> structure_footprints(const World& world, double z_min = 0.5, double z_max = 1.7);
/// Footprints of the day's parked vehicles (rectangles), id = the space id.
std::vector<Footprint> parked_vehicle_footprints(const DayPlan& plan);

}  // namespace perennial::simulation
