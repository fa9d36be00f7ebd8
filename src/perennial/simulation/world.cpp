#include "perennial/simulation/world.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "perennial/core/error.hpp"
#include "perennial/simulation/random.hpp"

namespace perennial::simulation {
namespace {

constexpr double kPi = std::numbers::pi;

struct KindName {
  StructureKind kind;
  const char* name;
};
constexpr std::array<KindName, 9> kKindNames{{{StructureKind::kBuilding, "building"},
                                              {StructureKind::kTreeTrunk, "tree_trunk"},
                                              {StructureKind::kCanopy, "canopy"},
                                              {StructureKind::kStreetLight, "street_light"},
                                              {StructureKind::kPost, "post"},
                                              {StructureKind::kKerb, "kerb"},
                                              {StructureKind::kBush, "bush"},
                                              {StructureKind::kWall, "wall"},
                                              {StructureKind::kOther, "other"}}};
struct MaterialName {
  Material material;
  const char* name;
};
constexpr std::array<MaterialName, 10> kMaterialNames{{{Material::kAsphalt, "asphalt"},
                                                       {Material::kConcrete, "concrete"},
                                                       {Material::kBrick, "brick"},
                                                       {Material::kBark, "bark"},
                                                       {Material::kFoliage, "foliage"},
                                                       {Material::kMetal, "metal"},
                                                       {Material::kCarPaint, "car_paint"},
                                                       {Material::kGlass, "glass"},
                                                       {Material::kRubber, "rubber"},
                                                       {Material::kClothes, "clothes"}}};

/// A box from its axis-aligned extent.
BoxShape aabb(double x0, double y0, double x1, double y1, double z0, double z1) {
  return BoxShape{{0.5 * (x0 + x1), 0.5 * (y0 + y1)}, 0.0, x1 - x0, y1 - y0, z0, z1};
}

struct Builder {
  World w;
  std::mt19937_64 rng{20210406};
  int counter = 0;
  void add(StructureKind kind, bool fixed, Material m, std::vector<Shape> shapes, const char* prefix) {
    w.structures.push_back({fmt::format("{}-{:03d}", prefix, ++counter), kind, fixed, m, std::move(shapes)});
  }
  void building(double x0, double y0, double x1, double y1, double h, Material m = Material::kConcrete) {
    add(StructureKind::kBuilding, true, m, {aabb(x0, y0, x1, y1, 0.0, h)}, "building");
  }
  void tree(double x, double y) {
    const double r = uniform(rng, 0.14, 0.26);
    const double trunk_h = uniform(rng, 2.8, 3.6);
    add(StructureKind::kTreeTrunk, true, Material::kBark, {CylinderShape{{x, y}, r, 0.0, trunk_h}}, "trunk");
    const double cr = uniform(rng, 2.3, 3.3);
    add(StructureKind::kCanopy, false, Material::kFoliage,
        {EllipsoidShape{{x + uniform(rng, -0.3, 0.3), y + uniform(rng, -0.3, 0.3)}, cr, trunk_h - 0.4,
                        trunk_h + uniform(rng, 3.5, 5.0)}},
        "canopy");
  }
  void street_light(double x, double y, double arm_yaw) {
    const double h = 6.5;
    add(StructureKind::kStreetLight, true, Material::kMetal,
        {CylinderShape{{x, y}, 0.09, 0.0, h},
         BoxShape{{x + 0.6 * std::cos(arm_yaw), y + 0.6 * std::sin(arm_yaw)}, arm_yaw, 1.2, 0.3, h - 0.25, h}},
        "light");
  }
  void post(double x, double y, double r, double h) {
    add(StructureKind::kPost, true, Material::kMetal, {CylinderShape{{x, y}, r, 0.0, h}}, "post");
  }
  void kerb(double x0, double y0, double x1, double y1) {
    add(StructureKind::kKerb, false, Material::kConcrete, {aabb(x0, y0, x1, y1, 0.0, 0.14)}, "kerb");
  }
  void bush(double x, double y, double length, double width, double h) {
    add(StructureKind::kBush, false, Material::kFoliage, {BoxShape{{x, y}, 0.0, length, width, 0.0, h}}, "bush");
  }
  /// A row of `n` spaces side by side along +x starting at x0, long axis pointing `yaw` (+-pi/2).
  void row(const std::string& area, double x0, double y_center, int n, double yaw) {
    const int base = static_cast<int>(w.spaces.size());
    for (int i = 0; i < n; ++i)
      w.spaces.push_back({fmt::format("{}-{:03d}", area, base + i + 1), area, {x0 + 1.25 + 2.5 * i, y_center}, yaw,
                          5.0, 2.5});
  }
};

}  // namespace

const char* to_string(StructureKind kind) {
  for (const auto& k : kKindNames)
    if (k.kind == kind) return k.name;
  return "other";
}

StructureKind structure_kind_from_string(const std::string& name) {
  for (const auto& k : kKindNames)
    if (name == k.name) return k.kind;
  throw OptionsError(fmt::format("unknown structure kind '{}'", name));
}

const char* to_string(Material m) {
  for (const auto& k : kMaterialNames)
    if (k.material == m) return k.name;
  return "concrete";
}

Material material_from_string(const std::string& name) {
  for (const auto& k : kMaterialNames)
    if (name == k.name) return k.material;
  throw OptionsError(fmt::format("unknown material '{}'", name));
}

World default_world() {
  Builder b;
  // Central alley y in [-3, 3], x in [0, 140]: 52 spaces on each side (area A).
  b.row("A", 5.0, 5.5, 52, kPi / 2);
  b.row("A", 5.0, -5.5, 52, -kPi / 2);
  // Second parking area (B) on both sides of the north road (y in [15.2, 21.2]).
  b.row("B", 10.0, 12.7, 44, -kPi / 2);
  b.row("B", 10.0, 23.7, 44, kPi / 2);
  // Kerbs behind the rows (in segments, as real kerbs have gaps for pedestrians).
  for (double x = 5.0; x < 135.0; x += 26.0) {
    b.kerb(x, 8.05, x + 25.0, 8.2);
    b.kerb(x, -8.2, x + 25.0, -8.05);
  }
  for (double x = 10.0; x < 120.0; x += 22.0) b.kerb(x, 26.2, x + 21.0, 26.35);
  // Tree strips close to the parked cars, with bushes between the trunks (some taller than 1 m).
  for (int k = 0; k < 10; ++k) {
    const double x = 11.25 + 12.5 * k;
    b.tree(x, 9.1);
    if (k < 9) b.bush(x + 6.25, 9.1, uniform(b.rng, 2.0, 4.0), 0.9, k % 3 == 0 ? 1.4 : uniform(b.rng, 0.5, 0.9));
  }
  for (int k = 0; k < 9; ++k) {
    const double x = 8.75 + 15.0 * k;
    b.tree(x, -9.1);
    if (k % 2 == 1) b.bush(x + 4.0, -9.1, 2.5, 1.0, uniform(b.rng, 0.6, 1.0));
  }
  // A hedge north of area B (foliage, changes with the seasons: not fixed).
  for (double x = 10.0; x < 120.0; x += 37.0)
    b.add(StructureKind::kWall, false, Material::kFoliage, {aabb(x, 26.7, x + 34.0, 27.6, 0.0, 1.5)}, "hedge");
  // Street lights along the alley and the roads, posts at the row ends and bollards on the sidewalk.
  for (const double x : {20.0, 50.0, 80.0, 110.0}) b.street_light(x, -9.7, kPi / 2);
  for (const double x : {26.0, 64.0, 102.0}) b.street_light(x, 8.6, -kPi / 2);
  for (const double y : {-20.0, 0.0, 20.0}) b.street_light(-10.6, y, 0.0);
  for (const double y : {-20.0, 0.0, 12.0}) b.street_light(150.6, y, kPi);
  for (const auto& [x, y] : std::array<std::pair<double, double>, 6>{
           {{2.5, -9.5}, {137.5, -9.5}, {2.5, 9.5}, {137.5, 9.5}, {7.5, 27.0}, {122.5, 27.0}}})
    b.post(x, y, 0.06, 2.4);
  for (double x = 56.0; x <= 64.0; x += 2.0) b.post(x, -13.0, 0.08, 0.95);
  // Buildings around the lot.
  b.building(0.0, -32.0, 55.0, -14.0, 12.0);
  b.building(65.0, -30.0, 139.0, -14.0, 9.0, Material::kBrick);
  b.building(5.0, 31.0, 50.0, 44.0, 10.0);
  b.building(60.0, 32.0, 128.0, 46.0, 14.0);
  b.building(128.0, 36.0, 136.0, 42.0, 4.0);
  b.building(-35.0, -25.0, -15.0, 20.0, 8.0, Material::kBrick);
  b.building(154.0, -32.0, 180.0, 8.0, 11.0);
  // The route: north up the west road, twice east along the central alley (with a loop by the east road,
  // the north road and the west road in between), then south down the east road. About 540 m.
  b.w.route.waypoints = {{-4.5, -28.0}, {-4.5, -1.5}, {147.5, -1.5}, {147.5, 19.7},
                         {-7.5, 19.7},  {-7.5, -1.5}, {144.5, -1.5}, {144.5, -28.0}};
  b.w.route.stops = {{185.0, 3.0}, {460.0, 2.0}};
  // Moving objects: pedestrians on the sidewalks and along the alley, cars looping against the ego's way.
  b.w.moving_paths = {
      {"walk-alley-north", true, {{6.0, 2.65}, {134.0, 2.65}}},
      {"walk-alley-south", true, {{6.0, -2.75}, {134.0, -2.75}}},
      {"walk-strip", true, {{4.0, 9.95}, {124.0, 9.95}}},
      {"walk-sidewalk", true, {{0.0, -11.5}, {140.0, -11.5}}},
      {"drive-loop", false, {{144.5, 1.3}, {-4.5, 1.3}, {-4.5, 16.7}, {144.5, 16.7}}},
  };
  validate_world(b.w);
  return b.w;
}

namespace {

struct Rect {
  Vec2 c;
  double cy, sy, hl, hw;
};

bool rects_overlap(const ParkingSpace& a, const ParkingSpace& b) {
  // Separating axis test on the two rectangles (shrunk 1 mm so touching spaces do not count).
  const Rect ra{a.center, std::cos(a.yaw), std::sin(a.yaw), 0.5 * a.length - 1e-3, 0.5 * a.width - 1e-3};
  const Rect rb{b.center, std::cos(b.yaw), std::sin(b.yaw), 0.5 * b.length - 1e-3, 0.5 * b.width - 1e-3};
  const Vec2 d{rb.c.x - ra.c.x, rb.c.y - ra.c.y};
  for (const Rect* r : {&ra, &rb}) {
    const Vec2 axes[2] = {{r->cy, r->sy}, {-r->sy, r->cy}};
    for (const Vec2& ax : axes) {
      auto radius = [&](const Rect& q) {
        return q.hl * std::abs(q.cy * ax.x + q.sy * ax.y) + q.hw * std::abs(-q.sy * ax.x + q.cy * ax.y);
      };
      if (std::abs(d.x * ax.x + d.y * ax.y) > radius(ra) + radius(rb)) return false;
    }
  }
  return true;
}

}  // namespace

void validate_world(const World& world) {
  if (world.route.waypoints.size() < 2) throw OptionsError("world: the route needs at least 2 waypoints");
  if (!(world.route.corner_radius_m > 0.5)) throw OptionsError("world: route corner_radius_m must be > 0.5 m");
  if (!(world.route.cruise_speed_mps > 0.5 && world.route.max_lateral_accel_mps2 > 0.1 &&
        world.route.max_accel_mps2 > 0.05 && world.route.max_decel_mps2 > 0.05))
    throw OptionsError("world: route speed and acceleration limits must be positive");
  for (const Structure& s : world.structures) {
    if (s.shapes.empty()) throw OptionsError(fmt::format("world: structure '{}' has no shape", s.id));
    for (const Shape& shape : s.shapes) {
      const bool ok = std::visit(
          [](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, BoxShape>) return v.length > 0 && v.width > 0 && v.z_max > v.z_min;
            else return v.radius > 0 && v.z_max > v.z_min;
          },
          shape);
      if (!ok) throw OptionsError(fmt::format("world: structure '{}' has a shape with a non-positive size", s.id));
    }
  }
  for (std::size_t i = 0; i < world.spaces.size(); ++i) {
    const ParkingSpace& a = world.spaces[i];
    if (!(a.length > 3.0 && a.width > 1.5))
      throw OptionsError(fmt::format("world: parking space '{}' is smaller than 3 x 1.5 m", a.id));
    for (std::size_t j = i + 1; j < world.spaces.size(); ++j)
      if (std::abs(a.center.x - world.spaces[j].center.x) < 6.0 &&
          std::abs(a.center.y - world.spaces[j].center.y) < 6.0 && rects_overlap(a, world.spaces[j]))
        throw OptionsError(fmt::format("world: parking spaces '{}' and '{}' overlap", a.id, world.spaces[j].id));
  }
  for (const MovingPath& p : world.moving_paths)
    if (p.points.size() < 2) throw OptionsError(fmt::format("world: moving path '{}' needs >= 2 points", p.id));
}

std::vector<Primitive> structure_primitives(const World& world) {
  std::vector<Primitive> out;
  for (std::size_t i = 0; i < world.structures.size(); ++i) {
    const Structure& s = world.structures[i];
    const auto id = static_cast<std::uint32_t>(i);
    for (const Shape& shape : s.shapes) {
      std::visit(
          [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, BoxShape>)
              out.push_back(Primitive::box(v.center.x, v.center.y, v.yaw, v.length, v.width, v.z_min, v.z_max,
                                           s.material, id));
            else if constexpr (std::is_same_v<T, CylinderShape>)
              out.push_back(Primitive::cylinder(v.center.x, v.center.y, v.radius, v.z_min, v.z_max, s.material, id));
            else
              out.push_back(Primitive::ellipsoid(v.center.x, v.center.y, v.radius, v.z_min, v.z_max, s.material, id));
          },
          shape);
    }
  }
  return out;
}

}  // namespace perennial::simulation
