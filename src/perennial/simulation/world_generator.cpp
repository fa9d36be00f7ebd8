#include "perennial/simulation/world_generator.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "perennial/core/error.hpp"
#include "perennial/simulation/random.hpp"
#include "perennial/simulation/route.hpp"

namespace perennial::simulation {
namespace {

constexpr double kPi = std::numbers::pi;

/// The generator's draws: our own uniform (std distributions differ between standard libraries, and the
/// same seed must give the same file everywhere).
struct Draw {
  std::mt19937_64 rng;
  double operator()(Range r) { return uniform(rng, r.lo, r.hi); }
  int operator()(IntRange r) {
    return r.lo + static_cast<int>(std::min<double>(uniform01(rng) * (r.hi - r.lo + 1), r.hi - r.lo));
  }
  bool chance(double p) { return uniform01(rng) < p; }
};

struct Lot {
  World w;
  Draw draw;
  int counter = 0;
  void add(StructureKind kind, bool fixed, Material m, std::vector<Shape> shapes, const char* prefix) {
    w.structures.push_back({fmt::format("{}-{:03d}", prefix, ++counter), kind, fixed, m, std::move(shapes)});
  }
  void kerb(double x0, double y0, double x1, double y1) {
    add(StructureKind::kKerb, false, Material::kConcrete, {axis_aligned_box(x0, y0, x1, y1, 0.0, 0.14)},
        "kerb");
  }
  /// Kerb segments of 20-30 m with 1 m gaps (pedestrian crossings) along y in [y0, y1], x in [x0, x1].
  void kerb_line(double x0, double x1, double y0, double y1) {
    for (double x = x0; x < x1 - 0.5;) {
      const double end = std::min(x1, x + draw(Range{20.0, 30.0}));
      kerb(x, y0, end, y1);
      x = end + 1.0;
    }
  }
  void tree(double x, double y) {
    const double r = draw(Range{0.14, 0.26});
    const double trunk_h = draw(Range{2.8, 3.6});
    add(StructureKind::kTreeTrunk, true, Material::kBark, {CylinderShape{{x, y}, r, 0.0, trunk_h}}, "trunk");
    add(StructureKind::kCanopy, false, Material::kFoliage,
        {EllipsoidShape{{x + draw(Range{-0.3, 0.3}), y + draw(Range{-0.3, 0.3})},
                        draw(Range{2.3, 3.3}),
                        trunk_h - 0.4,
                        trunk_h + draw(Range{3.5, 5.0})}},
        "canopy");
  }
  void street_light(double x, double y, double arm_yaw) {
    add(StructureKind::kStreetLight, true, Material::kMetal, street_light_shapes(x, y, arm_yaw), "light");
  }
  void post(double x, double y, double r, double h) {
    add(StructureKind::kPost, true, Material::kMetal, {CylinderShape{{x, y}, r, 0.0, h}}, "post");
  }
  void hedge(double x0, double y0, double x1, double y1, double h) {
    add(StructureKind::kWall, false, Material::kFoliage, {axis_aligned_box(x0, y0, x1, y1, 0.0, h)}, "hedge");
  }
  void bush(double x, double y, double length, double width, double h) {
    add(StructureKind::kBush, false, Material::kFoliage, {BoxShape{{x, y}, 0.0, length, width, 0.0, h}},
        "bush");
  }
  void building(double x0, double y0, double x1, double y1, Range height) {
    if (x1 - x0 < 4.0 || y1 - y0 < 4.0) return;  // no room left there
    const Material m = draw.chance(0.35) ? Material::kBrick : Material::kConcrete;
    add(StructureKind::kBuilding, true, m, {axis_aligned_box(x0, y0, x1, y1, 0.0, draw(height))}, "building");
  }
  /// `count` spaces side by side along +x from x = 0, long axis `yaw` (+-pi/2), centre line y.
  void row(const std::string& area, int count, double width, double length, double y, double yaw) {
    const std::size_t base = w.spaces.size();
    for (int i = 0; i < count; ++i)
      w.spaces.push_back({fmt::format("{}-{:03d}", area, base + static_cast<std::size_t>(i) + 1), area,
                          Vec2{(i + 0.5) * width, y}, yaw, length, width});
  }
};

void check_range(Range r, double min, const char* name) {
  if (!(std::isfinite(r.lo) && std::isfinite(r.hi) && r.lo <= r.hi && r.lo >= min))
    throw OptionsError(fmt::format("world generator: {} must be a range lo <= hi with lo >= {} (got {}..{})",
                                   name, min, r.lo, r.hi));
}
void check_range(IntRange r, int min, const char* name) {
  if (!(r.lo <= r.hi && r.lo >= min))
    throw OptionsError(fmt::format("world generator: {} must be a range lo <= hi with lo >= {} (got {}..{})",
                                   name, min, r.lo, r.hi));
}

}  // namespace

void WorldGeneratorOptions::validate() const {
  if (shape != "any" && shape != "rectangle" && shape != "L")
    throw OptionsError(fmt::format("world generator: shape '{}' is not any, rectangle or L", shape));
  if (!(l_shape_share >= 0.0 && l_shape_share <= 1.0 && tree_strip_share >= 0.0 && tree_strip_share <= 1.0 &&
        hedge_share >= 0.0 && hedge_share <= 1.0))
    throw OptionsError("world generator: shares must be in [0, 1]");
  check_range(alleys, 1, "alleys");
  if (alleys.hi > 8) throw OptionsError("world generator: alleys must be at most 8");
  if (shape == "L" && alleys.hi < 2) throw OptionsError("world generator: an L needs alleys up to >= 2");
  check_range(spaces_per_row, 4, "spaces_per_row");
  if (spaces_per_row.hi > 200) throw OptionsError("world generator: spaces_per_row must be at most 200");
  check_range(short_row_share, 0.2, "short_row_share");
  if (short_row_share.hi > 0.85) throw OptionsError("world generator: short_row_share must be at most 0.85");
  // Bounds that keep the layout's own clearances true (the route corridor, the fillets, the strips).
  check_range(space_length_m, 4.0, "space_length_m");
  check_range(space_width_m, 2.0, "space_width_m");
  check_range(alley_width_m, 5.0, "alley_width_m");
  check_range(strip_width_m, 0.0, "strip_width_m");
  check_range(side_road_clearance_m, 4.5, "side_road_clearance_m");
  check_range(outer_road_gap_m, 8.0, "outer_road_gap_m");
  check_range(tree_spacing_m, 5.0, "tree_spacing_m");
  if (!(street_light_spacing_m >= 10.0))
    throw OptionsError("world generator: street_light_spacing_m must be >= 10");
  check_range(buildings, 0, "buildings");
  check_range(building_height_m, 2.5, "building_height_m");
  check_range(building_depth_m, 4.0, "building_depth_m");
  check_range(building_setback_m, 2.5, "building_setback_m");
  check_range(corner_radius_m, 3.0, "corner_radius_m");
  if (corner_radius_m.hi > 8.0) throw OptionsError("world generator: corner_radius_m must be at most 8");
  check_range(cruise_speed_mps, 1.0, "cruise_speed_mps");
  check_range(max_lateral_deviation_m, 0.0, "max_lateral_deviation_m");
  if (max_lateral_deviation_m.hi > 0.5)
    throw OptionsError("world generator: max_lateral_deviation_m must be at most 0.5");
  check_range(stops, 0, "stops");
}

World generate_world(std::uint64_t seed, const WorldGeneratorOptions& o) {
  o.validate();
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32), 0x776f726cu};
  Lot lot{World{}, Draw{std::mt19937_64(seq)}};
  Draw& draw = lot.draw;
  World& w = lot.w;

  // Layout: alleys k = 0..n-1 along x at y[k]; the first m are long (x_long), the others short (an L).
  const bool l_shape =
      o.shape == "L" || (o.shape == "any" && o.alleys.hi >= 2 && draw.chance(o.l_shape_share));
  const int n = l_shape ? std::max(2, draw(o.alleys)) : draw(o.alleys);
  const int m = l_shape ? draw(IntRange{1, n - 1}) : n;
  const double L = draw(o.space_length_m), W = draw(o.space_width_m), A = draw(o.alley_width_m);
  const int n_long = draw(o.spaces_per_row);
  const int n_short =
      l_shape ? std::max(4, static_cast<int>(std::lround(n_long * draw(o.short_row_share)))) : n_long;
  const double c = draw(o.side_road_clearance_m);
  const double x_long = n_long * W, x_short = n_short * W;
  const double x_w = -c, x_east_long = x_long + c, x_east_short = x_short + c;
  std::vector<double> y(static_cast<std::size_t>(n)), strip(static_cast<std::size_t>(n), 0.0);
  for (int k = 1; k < n; ++k) {
    strip[static_cast<std::size_t>(k)] =
        draw(o.strip_width_m);  // between alley k-1's north row and k's south
    y[static_cast<std::size_t>(k)] =
        y[static_cast<std::size_t>(k - 1)] + A + 2.0 * L + strip[static_cast<std::size_t>(k)];
  }
  auto yk = [&](int k) { return y[static_cast<std::size_t>(k)]; };
  auto row_end = [&](int k) { return k < m ? x_long : x_short; };
  auto east_road = [&](int k) { return k < m ? x_east_long : x_east_short; };
  const char* const kAreas = "ABCDEFGH";
  for (int k = 0; k < n; ++k) {
    const std::string area(1, kAreas[k]);
    const int count = k < m ? n_long : n_short;
    lot.row(area, count, W, L, yk(k) - 0.5 * A - 0.5 * L, -0.5 * kPi);
    lot.row(area, count, W, L, yk(k) + 0.5 * A + 0.5 * L, 0.5 * kPi);
  }
  const double south_edge = yk(0) - 0.5 * A - L;      // back of the southernmost row
  const double north_edge = yk(n - 1) + 0.5 * A + L;  // back of the northernmost row
  const double y_north_road = north_edge + draw(o.side_road_clearance_m);
  const double x_outer = x_w - draw(o.outer_road_gap_m);
  const double y_start = south_edge - 30.0;

  // Strips between back-to-back rows: kerbs, trees with bushes between, street lights.
  for (int k = 1; k < n; ++k) {
    const double s = strip[static_cast<std::size_t>(k)];
    if (s < 0.4) continue;  // the rows touch
    const double y0 = yk(k - 1) + 0.5 * A + L, y1 = y0 + s, yc = 0.5 * (y0 + y1);
    const double x1 = std::min(row_end(k - 1), row_end(k));
    lot.kerb_line(0.0, x1, y0 + 0.02, y0 + 0.17);
    lot.kerb_line(0.0, x1, y1 - 0.17, y1 - 0.02);
    if (s >= 1.5 && draw.chance(o.tree_strip_share)) {
      const double spacing = draw(o.tree_spacing_m);
      for (double x = draw(Range{2.0, 0.5 * spacing}); x < x1 - 2.0; x += spacing) {
        lot.tree(x, yc);
        if (x + spacing < x1 - 2.0 && draw.chance(0.6)) {
          const double length = draw(Range{1.5, std::min(4.0, spacing - 3.0)});
          lot.bush(x + 0.5 * spacing, yc, length, s - 0.6, draw(Range{0.5, 1.4}));
        }
      }
    } else if (s >= 0.8) {
      for (double x = draw(Range{5.0, 15.0}); x < x1 - 2.0; x += o.street_light_spacing_m)
        lot.street_light(x, yc, draw.chance(0.5) ? 0.5 * kPi : -0.5 * kPi);
    }
    lot.post(-0.4, yc, 0.06, 2.4);  // row-end posts by the west road
  }
  // Outer row edges: kerb, then a hedge or street lights behind it. South (alley 0), north (last alley),
  // and the long rows' exposed back in the notch of an L.
  struct Edge {
    double x0, x1, y, dir;  // dir: +1 the outside is to the north, -1 to the south
  };
  std::vector<Edge> edges{{0.0, x_long, south_edge, -1.0}, {0.0, row_end(n - 1), north_edge, 1.0}};
  if (l_shape) edges.push_back({x_short, x_long, yk(m - 1) + 0.5 * A + L, 1.0});
  for (const Edge& e : edges) {
    const double k0 = e.y + e.dir * 0.02, k1 = e.y + e.dir * 0.17;
    lot.kerb_line(e.x0, e.x1, std::min(k0, k1), std::max(k0, k1));
    if (draw.chance(o.hedge_share)) {
      const double h0 = e.y + e.dir * 1.0, h1 = e.y + e.dir * draw(Range{1.6, 2.0});
      const double h = draw(Range{1.1, 1.8});
      for (double x = e.x0; x < e.x1 - 1.0;) {
        const double end = std::min(e.x1, x + draw(Range{25.0, 40.0}));
        lot.hedge(x, std::min(h0, h1), end, std::max(h0, h1), h);
        x = end + 1.5;
      }
    }
    for (double x = e.x0 + draw(Range{5.0, 15.0}); x < e.x1 - 2.0; x += o.street_light_spacing_m)
      lot.street_light(x, e.y + e.dir * 0.6, -e.dir * 0.5 * kPi);
    lot.post(e.x0 + (e.x0 == 0.0 ? -0.4 : 0.4), e.y + e.dir * 0.6, 0.06, 2.4);
    lot.post(e.x1 + 0.4, e.y + e.dir * 0.6, 0.06, 2.4);
  }
  // Bollards on the south sidewalk.
  const double bollards_x = draw(Range{0.3, 0.7}) * x_long;
  for (int k = 0; k < 5; ++k) lot.post(bollards_x + 2.0 * k, south_edge - 3.0, 0.08, 0.95);
  // Trees between the west road and the outer road.
  const double x_mid = 0.5 * (x_w + x_outer);
  for (double yy = y_start + 10.0; yy < y_north_road - 10.0; yy += draw(o.tree_spacing_m))
    lot.tree(x_mid, yy);

  // Buildings: the notch of an L, then around the lot (south, north, east, west) until `buildings`.
  const auto setback = [&] { return draw(o.building_setback_m); };
  const auto depth = [&] { return draw(o.building_depth_m); };
  // (Each draw in its own statement: the order of a call's arguments is unspecified, the seed's world not.)
  if (l_shape) {
    const double x0 = x_east_short + setback();
    const double y0 = yk(m - 1) + 0.5 * A + L + 2.0 + setback();
    const double x1 = x_long + draw(Range{0.0, 10.0});
    const double y1 = y_north_road + draw(Range{0.0, 8.0});
    lot.building(x0, y0, x1, y1, o.building_height_m);
  }
  const int buildings = draw(o.buildings);
  for (int b = 0; b < buildings; ++b) {
    double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
    switch (b % 4) {
      case 0: {  // south, between the entry road(s) and the sidewalk
        y1 = south_edge - 2.0 - setback();
        y0 = y1 - depth();
        x0 = x_w + 3.0 + draw(Range{0.0, 0.4}) * x_long;
        x1 = std::min(x_east_long - 3.0, x0 + draw(Range{20.0, 60.0}));
        break;
      }
      case 1: {  // north, beyond the north road
        y0 = y_north_road + 2.0 + setback();
        y1 = y0 + depth();
        x0 = x_outer + draw(Range{-10.0, 0.3 * x_long});
        x1 = x0 + draw(Range{20.0, 70.0});
        break;
      }
      case 2: {  // east, beyond the long alleys' east road
        x0 = x_east_long + 2.0 + setback();
        x1 = x0 + depth();
        y0 = south_edge + draw(Range{-25.0, 0.0});
        y1 = std::min(y0 + draw(Range{15.0, 50.0}), yk(m - 1) + 0.5 * A + L);
        break;
      }
      default: {  // west, beyond the outer road
        x1 = x_outer - 2.0 - setback();
        x0 = x1 - depth();
        y0 = y_start + draw(Range{0.0, 20.0});
        y1 = y0 + draw(Range{15.0, 50.0});
        break;
      }
    }
    lot.building(x0, y0, x1, y1, o.building_height_m);
  }

  // The route: in from the south by a side road, every alley in turn, out by the north road and back
  // south by the outer road. The L's long-to-short alley change is on the west side (no route through
  // the notch): alley m-1 is driven westward.
  bool east = l_shape ? (m % 2 == 0) : draw.chance(0.5);  // direction of alley 0
  RouteSpec& r = w.route;
  r.waypoints.push_back({east ? x_w : x_east_long, y_start});
  for (int k = 0; k < n; ++k, east = !east) {
    const double from = east ? x_w : east_road(k), to = east ? east_road(k) : x_w;
    r.waypoints.push_back({from, yk(k)});
    r.waypoints.push_back({to, yk(k)});
  }
  r.waypoints.push_back({r.waypoints.back().x, y_north_road});
  r.waypoints.push_back({x_outer, y_north_road});
  r.waypoints.push_back({x_outer, y_start});
  r.corner_radius_m = draw(o.corner_radius_m);
  r.cruise_speed_mps = draw(o.cruise_speed_mps);
  r.max_lateral_deviation_m = draw(o.max_lateral_deviation_m);
  const double length = build_nominal_path(r).length();
  const int stops = draw(o.stops);
  for (int k = 0; k < stops; ++k)
    r.stops.push_back({draw(Range{0.15, 0.85}) * length, draw(Range{1.0, 4.0})});
  std::sort(r.stops.begin(), r.stops.end(),
            [](const RouteStop& a, const RouteStop& b) { return a.s_m < b.s_m; });

  // Pedestrians: the south sidewalk, and the edge of each alley (they ignore the car, as in the
  // default lot; the car drives the alley's centre).
  w.moving_paths.push_back(
      {"walk-sidewalk", true, {{0.5, south_edge - 2.3}, {x_long - 0.5, south_edge - 2.3}}});
  for (int k = 0; k < n; ++k)
    w.moving_paths.push_back({fmt::format("walk-alley-{}", kAreas[k]),
                              true,
                              {{1.0, yk(k) + 0.5 * A - 0.45}, {row_end(k) - 1.0, yk(k) + 0.5 * A - 0.45}}});

  w.name = fmt::format("generated lot {} ({}, {} alleys, {} spaces)", seed, l_shape ? "L" : "rectangle", n,
                       w.spaces.size());
  validate_world(w);
  return w;
}

}  // namespace perennial::simulation
