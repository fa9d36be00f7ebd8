#pragma once
// The simulated parking lot: static structures (buildings, trunks, canopies, street lights, posts, kerbs,
// bushes), parking spaces, the route driven every day and the paths of moving pedestrians and cars.
// Local ENU frame of `origin` [m] (x east, y north, z up; the ground is z = 0).
#include <string>
#include <variant>
#include <vector>

#include "perennial/core/georeference.hpp"
#include "perennial/core/pose2.hpp"
#include "perennial/simulation/primitives.hpp"

namespace perennial::simulation {

/// Box with a vertical axis: footprint centre, yaw of its length axis, size, vertical extent.
struct BoxShape {
  Vec2 center;
  double yaw = 0.0;
  double length = 1.0, width = 1.0;
  double z_min = 0.0, z_max = 1.0;
};
struct CylinderShape {
  Vec2 center;
  double radius = 0.1;
  double z_min = 0.0, z_max = 1.0;
};
/// Ellipsoid with a vertical axis (tree canopy): horizontal radius, spans [z_min, z_max].
struct EllipsoidShape {
  Vec2 center;
  double radius = 1.0;
  double z_min = 2.0, z_max = 4.0;
};
using Shape = std::variant<BoxShape, CylinderShape, EllipsoidShape>;

enum class StructureKind { kBuilding, kTreeTrunk, kCanopy, kStreetLight, kPost, kKerb, kBush, kWall, kOther };
const char* to_string(StructureKind kind);
StructureKind structure_kind_from_string(const std::string& name);  // throws OptionsError
const char* to_string(Material m);
Material material_from_string(const std::string& name);  // throws OptionsError

/// A static thing of the lot made of one or more shapes. `fixed` = part of the fixed-structure mask
/// (paper section V-B: buildings, trunks close to the cars, street lights, posts).
struct Structure {
  std::string id;
  StructureKind kind = StructureKind::kOther;
  bool fixed = false;
  Material material = Material::kConcrete;
  std::vector<Shape> shapes;
};

/// A parking space: centre, yaw of its long axis (pointing from the alley into the space), size.
struct ParkingSpace {
  std::string id;
  std::string area;
  Vec2 center;
  double yaw = 0.0;
  double length = 5.0, width = 2.5;
};

struct RouteStop {
  double s_m = 0.0;         ///< arc length along the nominal route where the car stops
  double duration_s = 2.0;  ///< standstill
};

/// The nominal route (the same every day): a polyline whose corners are rounded with `corner_radius_m`
/// and smoothed; the speed profile respects the speed and acceleration limits.
struct RouteSpec {
  std::vector<Vec2> waypoints;
  double corner_radius_m = 6.0;
  double cruise_speed_mps = 5.0;
  double max_lateral_accel_mps2 = 1.4;
  double max_accel_mps2 = 0.9;
  double max_decel_mps2 = 1.4;
  double start_standstill_s = 3.0;
  double end_standstill_s = 2.0;
  std::vector<RouteStop> stops;
  double max_lateral_deviation_m = 0.3;  ///< day-to-day driving deviation from the nominal line (max)
};

/// A path a moving object follows: a pedestrian walks it back and forth, a car loops it (closed polyline).
struct MovingPath {
  std::string id;
  bool pedestrian = true;
  std::vector<Vec2> points;
};

struct World {
  std::string name = "perennial default campus parking lot";
  GeoPoint origin = GeoPoint{47.24880, -1.55000, 40.0};
  std::vector<Structure> structures;
  std::vector<ParkingSpace> spaces;
  RouteSpec route;
  std::vector<MovingPath> moving_paths;
  [[nodiscard]] Georeference georeference() const { return Georeference(origin); }
};

/// The built-in lot, modelled on the paper's site: a 140 m central alley between two rows of spaces,
/// a second parking area along the north road, buildings around, trees, street lights, posts, kerbs, bushes.
World default_world();

/// Validates a world (positive sizes, spaces not overlapping each other or a structure, >= 2 waypoints);
/// throws OptionsError naming the offending element.
void validate_world(const World& world);

/// Ray-casting primitives of the static structures (object id = index of the structure).
std::vector<Primitive> structure_primitives(const World& world);

}  // namespace perennial::simulation
