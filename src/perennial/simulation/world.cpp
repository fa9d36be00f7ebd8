#include "perennial/simulation/world.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <random>

#include "perennial/core/error.hpp"
#include "perennial/core/polygon.hpp"
#include "perennial/simulation/random.hpp"

namespace perennial::simulation {
BoxShape axis_aligned_box(double x0, double y0, double x1, double y1, double z_min, double z_max) {
  return BoxShape{{0.5 * (x0 + x1), 0.5 * (y0 + y1)}, 0.0, x1 - x0, y1 - y0, z_min, z_max};
}

std::vector<Shape> street_light_shapes(double x, double y, double arm_yaw) {
  const double h = 6.5;
  return {
      CylinderShape{{x, y}, 0.09, 0.0, h},
      BoxShape{{x + 0.6 * std::cos(arm_yaw), y + 0.6 * std::sin(arm_yaw)}, arm_yaw, 1.2, 0.3, h - 0.25, h}};
}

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

BoxShape aabb(double x0, double y0, double x1, double y1, double z0, double z1) {
  return axis_aligned_box(x0, y0, x1, y1, z0, z1);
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
        {EllipsoidShape{{x + uniform(rng, -0.3, 0.3), y + uniform(rng, -0.3, 0.3)},
                        cr,
                        trunk_h - 0.4,
                        trunk_h + uniform(rng, 3.5, 5.0)}},
        "canopy");
  }
  void street_light(double x, double y, double arm_yaw) {
    add(StructureKind::kStreetLight, true, Material::kMetal, street_light_shapes(x, y, arm_yaw), "light");
  }
  void post(double x, double y, double r, double h) {
    add(StructureKind::kPost, true, Material::kMetal, {CylinderShape{{x, y}, r, 0.0, h}}, "post");
  }
  void kerb(double x0, double y0, double x1, double y1) {
    add(StructureKind::kKerb, false, Material::kConcrete, {aabb(x0, y0, x1, y1, 0.0, 0.14)}, "kerb");
  }
  void bush(double x, double y, double length, double width, double h) {
    add(StructureKind::kBush, false, Material::kFoliage, {BoxShape{{x, y}, 0.0, length, width, 0.0, h}},
        "bush");
  }
  /// A row of `n` spaces side by side along +x starting at x0, long axis pointing `yaw` (+-pi/2).
  void row(const std::string& area, double x0, double y_center, int n, double yaw) {
    const int base = static_cast<int>(w.spaces.size());
    for (int i = 0; i < n; ++i)
      w.spaces.push_back({fmt::format("{}-{:03d}", area, base + i + 1),
                          area,
                          {x0 + 1.25 + 2.5 * i, y_center},
                          yaw,
                          5.0,
                          2.5});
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
    if (k < 9)
      b.bush(x + 6.25, 9.1, uniform(b.rng, 2.0, 4.0), 0.9, k % 3 == 0 ? 1.4 : uniform(b.rng, 0.5, 0.9));
  }
  for (int k = 0; k < 9; ++k) {
    const double x = 8.75 + 15.0 * k;
    b.tree(x, -9.1);
    if (k % 2 == 1) b.bush(x + 4.0, -9.1, 2.5, 1.0, uniform(b.rng, 0.6, 1.0));
  }
  // A hedge north of area B (foliage, changes with the seasons: not fixed).
  for (double x = 10.0; x < 120.0; x += 37.0)
    b.add(StructureKind::kWall, false, Material::kFoliage, {aabb(x, 26.7, x + 34.0, 27.6, 0.0, 1.5)},
          "hedge");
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

double cross(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

double point_segment_distance(Vec2 p, Vec2 a, Vec2 b) {
  const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
  const double u = l2 > 0.0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
  return std::hypot(p.x - a.x - u * dx, p.y - a.y - u * dy);
}

bool segments_cross(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  const double d1 = cross(c, d, a), d2 = cross(c, d, b), d3 = cross(a, b, c), d4 = cross(a, b, d);
  return ((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != 0 && d2 != 0 && d3 != 0 && d4 != 0;
}

double segment_segment_distance(Vec2 a, Vec2 b, Vec2 c, Vec2 d) {
  if (segments_cross(a, b, c, d)) return 0.0;
  return std::min({point_segment_distance(a, c, d), point_segment_distance(b, c, d),
                   point_segment_distance(c, a, b), point_segment_distance(d, a, b)});
}

/// `poly` convex, counter-clockwise.
bool inside(const Polygon& poly, Vec2 p) {
  for (std::size_t i = 0; i < poly.size(); ++i)
    if (cross(poly[i], poly[(i + 1) % poly.size()], p) < 0.0) return false;
  return true;
}

double segment_polygon_distance(Vec2 a, Vec2 b, const Polygon& poly) {
  if (inside(poly, a) || inside(poly, b)) return 0.0;
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, segment_segment_distance(a, b, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

double point_polygon_distance(Vec2 p, const Polygon& poly) {
  if (inside(poly, p)) return 0.0;
  double best = 1e300;
  for (std::size_t i = 0; i < poly.size(); ++i)
    best = std::min(best, point_segment_distance(p, poly[i], poly[(i + 1) % poly.size()]));
  return best;
}

Polygon rectangle(Vec2 c, double yaw, double length, double width) {
  const double cy = std::cos(yaw), sy = std::sin(yaw), hl = 0.5 * length, hw = 0.5 * width;
  auto at = [&](double u, double v) { return Vec2{c.x + u * cy - v * sy, c.y + u * sy + v * cy}; };
  return {at(-hl, -hw), at(hl, -hw), at(hl, hw), at(-hl, hw)};
}

/// Separating-axis test; a penetration of less than `tolerance` [m] (touching) does not count.
bool polygons_overlap(const Polygon& a, const Polygon& b, double tolerance) {
  for (const Polygon* poly : {&a, &b})
    for (std::size_t i = 0; i < poly->size(); ++i) {
      const Vec2 p = (*poly)[i], q = (*poly)[(i + 1) % poly->size()];
      const double n = std::hypot(q.x - p.x, q.y - p.y);
      const Vec2 ax{-(q.y - p.y) / n, (q.x - p.x) / n};
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (const Vec2& v : a)
        amin = std::min(amin, v.x * ax.x + v.y * ax.y), amax = std::max(amax, v.x * ax.x + v.y * ax.y);
      for (const Vec2& v : b)
        bmin = std::min(bmin, v.x * ax.x + v.y * ax.y), bmax = std::max(bmax, v.x * ax.x + v.y * ax.y);
      if (amax < bmin + tolerance || bmax < amin + tolerance) return false;
    }
  return true;
}

/// A shape's footprint: a rectangle, or a circle (empty polygon).
struct ShapeFootprint {
  Polygon polygon;
  Vec2 center;
  double radius = 0.0;
  double z_min = 0.0;
  const char* type = "box";
  [[nodiscard]] double distance_to_segment(Vec2 a, Vec2 b) const {
    return polygon.empty() ? std::max(0.0, point_segment_distance(center, a, b) - radius)
                           : segment_polygon_distance(a, b, polygon);
  }
  [[nodiscard]] bool overlaps(const Polygon& rect, double tolerance) const {
    return polygon.empty() ? point_polygon_distance(center, rect) < radius - tolerance
                           : polygons_overlap(polygon, rect, tolerance);
  }
};

ShapeFootprint footprint(const Shape& shape) {
  return std::visit(
      [](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        ShapeFootprint f;
        f.center = v.center;
        f.z_min = v.z_min;
        if constexpr (std::is_same_v<T, BoxShape>) {
          f.polygon = rectangle(v.center, v.yaw, v.length, v.width);
        } else {
          f.radius = v.radius;
          f.type = std::is_same_v<T, CylinderShape> ? "cylinder" : "ellipsoid";
        }
        return f;
      },
      shape);
}

bool finite(Vec2 p) { return std::isfinite(p.x) && std::isfinite(p.y); }

struct RoutePoint {
  double s, x, y;
  std::size_t segment;  ///< waypoint segment (0 = waypoints 1-2) the piece ending here belongs to
};

/// The route of `spec` (valid waypoints) as straight segments and fillet arcs of radius corner_radius_m
/// (shrunk where a segment is too short, as build_nominal_path does), arcs sampled every 2 degrees.
std::vector<RoutePoint> ideal_route(const RouteSpec& spec) {
  const auto& p = spec.waypoints;
  const std::size_t n = p.size();
  std::vector<double> seg(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) seg[i] = std::hypot(p[i + 1].x - p[i].x, p[i + 1].y - p[i].y);
  std::vector<RoutePoint> out{{0.0, p[0].x, p[0].y, 0}};
  auto line_to = [&](Vec2 q, std::size_t segment) {  // in pieces of <= 1 m, so an error can tell where
    const RoutePoint b = out.back();
    const double len = std::hypot(q.x - b.x, q.y - b.y);
    const int pieces = std::max(1, static_cast<int>(std::ceil(len)));
    for (int k = 1; k <= pieces; ++k) {
      const double u = static_cast<double>(k) / pieces;
      out.push_back({b.s + u * len, b.x + u * (q.x - b.x), b.y + u * (q.y - b.y), segment});
    }
  };
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2 u0{(p[i].x - p[i - 1].x) / seg[i - 1], (p[i].y - p[i - 1].y) / seg[i - 1]};
    const Vec2 u1{(p[i + 1].x - p[i].x) / seg[i], (p[i + 1].y - p[i].y) / seg[i]};
    const double turn = normalize_angle(std::atan2(u1.y, u1.x) - std::atan2(u0.y, u0.x));
    const double t_half = std::tan(0.5 * std::abs(turn));
    const double t = std::min({spec.corner_radius_m * t_half, 0.5 * seg[i - 1], 0.5 * seg[i]});
    if (t_half < 1e-9 || t <= 0.0) {
      line_to(p[i], i - 1);
      continue;
    }
    const double r = t / t_half, side = turn > 0 ? 1.0 : -1.0;
    const Vec2 a{p[i].x - t * u0.x, p[i].y - t * u0.y};
    const Vec2 c{a.x - side * r * u0.y, a.y + side * r * u0.x};  // centre, to the inside of the turn
    line_to(a, i - 1);
    const double phi0 = std::atan2(a.y - c.y, a.x - c.x);
    const int steps = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / (2.0 * kPi / 180.0))));
    for (int k = 1; k <= steps; ++k) {
      const double phi = phi0 + turn * k / steps;
      out.push_back({out.back().s + r * std::abs(turn) / steps, c.x + r * std::cos(phi),
                     c.y + r * std::sin(phi), k <= steps / 2 ? i - 1 : i});
    }
  }
  line_to(p[n - 1], n - 2);
  return out;
}

}  // namespace

void check_world(const World& world, const WorldSource* source) {
  auto line_of = [](const std::vector<int>& lines, std::size_t i) { return i < lines.size() ? lines[i] : 0; };
  auto fail = [&](int line, const std::string& what) {
    if (!source) throw OptionsError("world: " + what);
    if (line > 0) throw InputError(fmt::format("{}:{}: {}", source->file, line, what));
    throw InputError(fmt::format("{}: {}", source->file, what));
  };
  auto at_line = [&](int line) {
    return source && line > 0 ? fmt::format(" (line {})", line) : std::string();
  };
  const int origin_line = source ? source->origin_line : 0;
  const int route_line = source ? source->route_line : 0;
  auto waypoint_line = [&](std::size_t i) {
    const int l = source ? line_of(source->waypoint_lines, i) : 0;
    return l > 0 ? l : route_line;
  };
  auto space_line = [&](std::size_t i) { return source ? line_of(source->space_lines, i) : 0; };
  auto structure_line = [&](std::size_t i) { return source ? line_of(source->structure_lines, i) : 0; };
  auto path_line = [&](std::size_t i) { return source ? line_of(source->moving_path_lines, i) : 0; };

  // Origin on the globe.
  const GeoPoint& o = world.origin;
  if (!std::isfinite(o.latitude_deg) || o.latitude_deg < -90.0 || o.latitude_deg > 90.0)
    fail(origin_line, fmt::format("origin latitude_deg {} is outside [-90, 90]", o.latitude_deg));
  if (!std::isfinite(o.longitude_deg) || o.longitude_deg < -180.0 || o.longitude_deg > 180.0)
    fail(origin_line, fmt::format("origin longitude_deg {} is outside [-180, 180]", o.longitude_deg));
  if (!std::isfinite(o.altitude_m)) fail(origin_line, "origin altitude_m is not finite");

  // Route parameters and waypoints.
  const RouteSpec& rs = world.route;
  const auto& wp = rs.waypoints;
  if (wp.size() < 2) fail(route_line, "the route needs at least 2 waypoints");
  for (std::size_t i = 0; i < wp.size(); ++i)
    if (!finite(wp[i])) fail(waypoint_line(i), fmt::format("route waypoint {} is not finite", i + 1));
  for (std::size_t i = 0; i + 1 < wp.size(); ++i)
    if (std::hypot(wp[i + 1].x - wp[i].x, wp[i + 1].y - wp[i].y) < 1e-6)
      fail(waypoint_line(i + 1), fmt::format("route waypoints {} and {} coincide", i + 1, i + 2));
  for (std::size_t i = 1; i + 1 < wp.size(); ++i) {
    const double a0 = std::atan2(wp[i].y - wp[i - 1].y, wp[i].x - wp[i - 1].x);
    const double a1 = std::atan2(wp[i + 1].y - wp[i].y, wp[i + 1].x - wp[i].x);
    if (std::abs(normalize_angle(a1 - a0)) > 0.99 * kPi)
      fail(waypoint_line(i), fmt::format("the route turns back on itself at waypoint {}", i + 1));
  }
  if (!(rs.corner_radius_m > 0.5)) fail(route_line, "route corner_radius_m must be > 0.5 m");
  if (!(rs.cruise_speed_mps > 0.5 && rs.max_lateral_accel_mps2 > 0.1 && rs.max_accel_mps2 > 0.05 &&
        rs.max_decel_mps2 > 0.05))
    fail(route_line, "route speed and acceleration limits must be positive");
  if (!(rs.start_standstill_s >= 0.0 && rs.end_standstill_s >= 0.0))
    fail(route_line, "route start_standstill_s and end_standstill_s must be >= 0");
  if (!(rs.max_lateral_deviation_m >= 0.0 && rs.max_lateral_deviation_m <= 2.0))
    fail(route_line, "route max_lateral_deviation_m must be in [0, 2] m");
  // The route as defined: straight segments joined by fillet arcs (the simulator then smooths the curvature,
  // which moves the line by centimetres); the polyline of these points with their arc lengths.
  const std::vector<RoutePoint> smp = ideal_route(rs);
  const double route_length = smp.back().s;
  for (std::size_t i = 0; i < rs.stops.size(); ++i) {
    const RouteStop& st = rs.stops[i];
    const int l = source && line_of(source->stop_lines, i) > 0 ? line_of(source->stop_lines, i) : route_line;
    if (!(st.s_m > 0.0 && st.s_m < route_length))
      fail(l,
           fmt::format(
               "route stop at s_m = {} is not on the route: s_m must be in (0, {:.1f}) m, the route's length",
               st.s_m, route_length));
    if (!(st.duration_s >= 0.0))
      fail(l, fmt::format("route stop at s_m = {}: duration_s must be >= 0", st.s_m));
  }

  // Ids used once over every kind of item.
  struct Owner {
    const char* kind;
    int line;
  };
  std::map<std::string, Owner> ids;
  auto claim = [&](const std::string& id, const char* kind, int line) {
    if (id.empty()) fail(line, fmt::format("{} with an empty id", kind));
    const auto [it, fresh] = ids.emplace(id, Owner{kind, line});
    if (!fresh)
      fail(line,
           fmt::format("id '{}' is used twice: this {} and the {}{}", id, kind, it->second.kind,
                       source && it->second.line > 0 ? fmt::format(" at line {}", it->second.line) : ""));
  };
  for (std::size_t i = 0; i < world.spaces.size(); ++i)
    claim(world.spaces[i].id, "parking space", space_line(i));
  for (std::size_t i = 0; i < world.structures.size(); ++i)
    claim(world.structures[i].id, "structure", structure_line(i));
  for (std::size_t i = 0; i < world.moving_paths.size(); ++i)
    claim(world.moving_paths[i].id, "moving path", path_line(i));

  // Structures: positive sizes.
  std::vector<std::vector<ShapeFootprint>> obstacles(world.structures.size());
  for (std::size_t i = 0; i < world.structures.size(); ++i) {
    const Structure& s = world.structures[i];
    if (s.shapes.empty()) fail(structure_line(i), fmt::format("structure '{}' has no shape", s.id));
    for (const Shape& shape : s.shapes) {
      const bool ok = std::visit(
          [](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, BoxShape>)
              return v.length > 0 && v.width > 0 && v.z_max > v.z_min;
            else
              return v.radius > 0 && v.z_max > v.z_min;
          },
          shape);
      if (!ok)
        fail(structure_line(i), fmt::format("structure '{}' has a shape with a non-positive size", s.id));
      ShapeFootprint f = footprint(shape);
      if (f.z_min < kWorldHeadroomM) obstacles[i].push_back(std::move(f));
    }
  }

  // Parking spaces: sizes, overlaps, obstacles over them.
  std::vector<Polygon> space_rects(world.spaces.size());
  for (std::size_t i = 0; i < world.spaces.size(); ++i) {
    const ParkingSpace& a = world.spaces[i];
    if (!(a.length > 3.0 && a.width > 1.5))
      fail(space_line(i), fmt::format("parking space '{}' is smaller than 3 x 1.5 m", a.id));
    space_rects[i] = rectangle(a.center, a.yaw, a.length, a.width);
  }
  for (std::size_t i = 0; i < world.spaces.size(); ++i)
    for (std::size_t j = i + 1; j < world.spaces.size(); ++j)
      if (std::abs(world.spaces[i].center.x - world.spaces[j].center.x) < 6.0 &&
          std::abs(world.spaces[i].center.y - world.spaces[j].center.y) < 6.0 &&
          polygons_overlap(space_rects[i], space_rects[j], 1e-3))
        fail(space_line(j), fmt::format("parking spaces '{}'{} and '{}' overlap", world.spaces[i].id,
                                        at_line(space_line(i)), world.spaces[j].id));
  for (std::size_t i = 0; i < world.structures.size(); ++i)
    for (std::size_t k = 0; k < obstacles[i].size(); ++k)
      for (std::size_t j = 0; j < world.spaces.size(); ++j)
        if (obstacles[i][k].overlaps(space_rects[j], 1e-3))
          fail(structure_line(i),
               fmt::format("structure '{}' ({}, {} shape {}, from z = {} m) is over parking space '{}'{}",
                           world.structures[i].id, to_string(world.structures[i].kind), obstacles[i][k].type,
                           k + 1, obstacles[i][k].z_min, world.spaces[j].id, at_line(space_line(j))));

  // The car's corridor along the route line: clear of spaces and obstacles.
  const double half = kRouteHalfWidthM + rs.max_lateral_deviation_m;
  auto check_corridor = [&](auto&& distance, int line, const std::string& what) {
    double closest = 1e300;
    std::size_t at = 0;
    for (std::size_t k = 0; k + 1 < smp.size(); ++k)
      if (const double d = distance(Vec2{smp[k].x, smp[k].y}, Vec2{smp[k + 1].x, smp[k + 1].y}); d < closest)
        closest = d, at = k;
    if (closest < half) {
      const std::size_t seg = smp[at + 1].segment;
      fail(line,
           fmt::format("{} is on the route: {:.2f} m from the route line at s = {:.1f} m (route segment "
                       "from waypoint {} to {}{}); the car needs {:.3f} m each side (half its width + {} m "
                       "margin + max_lateral_deviation_m)",
                       what, closest, 0.5 * (smp[at].s + smp[at + 1].s), seg + 1, seg + 2,
                       at_line(waypoint_line(seg)), half, kRouteMarginM));
    }
  };
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const RoutePoint& p : smp)
    x0 = std::min(x0, p.x), y0 = std::min(y0, p.y), x1 = std::max(x1, p.x), y1 = std::max(y1, p.y);
  auto far_from_path = [&](const Polygon& poly, Vec2 c, double r) {
    double px0 = c.x - r, py0 = c.y - r, px1 = c.x + r, py1 = c.y + r;
    for (const Vec2& v : poly)
      px0 = std::min(px0, v.x), py0 = std::min(py0, v.y), px1 = std::max(px1, v.x), py1 = std::max(py1, v.y);
    return px1 < x0 - half || px0 > x1 + half || py1 < y0 - half || py0 > y1 + half;
  };
  for (std::size_t i = 0; i < world.structures.size(); ++i)
    for (std::size_t k = 0; k < obstacles[i].size(); ++k) {
      const ShapeFootprint& f = obstacles[i][k];
      if (far_from_path(f.polygon, f.center, f.radius)) continue;
      check_corridor([&](Vec2 a, Vec2 b) { return f.distance_to_segment(a, b); }, structure_line(i),
                     fmt::format("structure '{}' ({}, {} shape {}, from z = {} m)", world.structures[i].id,
                                 to_string(world.structures[i].kind), f.type, k + 1, f.z_min));
    }
  for (std::size_t j = 0; j < world.spaces.size(); ++j) {
    if (far_from_path(space_rects[j], world.spaces[j].center, 0.0)) continue;
    check_corridor([&](Vec2 a, Vec2 b) { return segment_polygon_distance(a, b, space_rects[j]); },
                   space_line(j), fmt::format("parking space '{}'", world.spaces[j].id));
  }

  for (std::size_t i = 0; i < world.moving_paths.size(); ++i) {
    const MovingPath& p = world.moving_paths[i];
    if (p.points.size() < 2) fail(path_line(i), fmt::format("moving path '{}' needs >= 2 points", p.id));
    for (const Vec2& q : p.points)
      if (!finite(q))
        fail(path_line(i), fmt::format("moving path '{}' has a point that is not finite", p.id));
  }
}

void validate_world(const World& world) { check_world(world, nullptr); }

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
              out.push_back(
                  Primitive::cylinder(v.center.x, v.center.y, v.radius, v.z_min, v.z_max, s.material, id));
            else
              out.push_back(
                  Primitive::ellipsoid(v.center.x, v.center.y, v.radius, v.z_min, v.z_max, s.material, id));
          },
          shape);
    }
  }
  return out;
}

}  // namespace perennial::simulation
