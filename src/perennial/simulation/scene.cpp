#include "perennial/simulation/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace perennial::simulation {
namespace {
constexpr double kMargin = 0.01;  // footprints are registered 1 cm larger, so rounding never misses a cell
constexpr double kTMin = 1e-6;
constexpr double kTiny = 1e-15;
}  // namespace

Scene::Scene(std::vector<Primitive> primitives, const SceneOptions& options)
    : primitives_(std::move(primitives)), options_(options) {
  std::vector<std::uint32_t> low, high;
  for (std::uint32_t i = 0; i < primitives_.size(); ++i)
    (primitives_[i].z1 <= options_.split_height_m ? low : high).push_back(i);
  low_ = build_grid(low, options_.low_cell_m);
  high_ = build_grid(high, options_.high_cell_m);
}

double Scene::max_height() const { return std::max(low_.z_max, high_.z_max); }

Scene::Grid Scene::build_grid(const std::vector<std::uint32_t>& members, double cell) const {
  Grid g;
  g.cell = cell;
  if (members.empty()) return g;
  double lo_x = std::numeric_limits<double>::infinity(), lo_y = lo_x, hi_x = -lo_x, hi_y = -lo_x;
  for (const std::uint32_t i : members) {
    double b[4];
    primitives_[i].bounds(b);
    lo_x = std::min(lo_x, b[0]), lo_y = std::min(lo_y, b[1]);
    hi_x = std::max(hi_x, b[2]), hi_y = std::max(hi_y, b[3]);
    g.z_max = std::max(g.z_max, primitives_[i].z1);
  }
  g.x0 = lo_x - cell;
  g.y0 = lo_y - cell;
  g.nx = static_cast<int>(std::ceil((hi_x - lo_x) / cell)) + 2;
  g.ny = static_cast<int>(std::ceil((hi_y - lo_y) / cell)) + 2;
  const std::size_t n = static_cast<std::size_t>(g.nx) * g.ny;
  g.cells.assign(n, Cell{0, 0, std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()});
  auto for_cells = [&](const Primitive& p, auto&& f) {
    double b[4];
    p.bounds(b);
    const int ix0 = std::clamp(static_cast<int>(std::floor((b[0] - kMargin - g.x0) / cell)), 0, g.nx - 1);
    const int iy0 = std::clamp(static_cast<int>(std::floor((b[1] - kMargin - g.y0) / cell)), 0, g.ny - 1);
    const int ix1 = std::clamp(static_cast<int>(std::floor((b[2] + kMargin - g.x0) / cell)), 0, g.nx - 1);
    const int iy1 = std::clamp(static_cast<int>(std::floor((b[3] + kMargin - g.y0) / cell)), 0, g.ny - 1);
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) f(static_cast<std::size_t>(iy) * g.nx + ix);
  };
  std::vector<std::uint32_t> counts(n + 1, 0);
  for (const std::uint32_t i : members) for_cells(primitives_[i], [&](std::size_t c) { ++counts[c + 1]; });
  for (std::size_t c = 0; c < n; ++c) counts[c + 1] += counts[c];
  g.items.resize(counts[n]);
  for (std::size_t c = 0; c < n; ++c) g.cells[c].begin = g.cells[c].end = counts[c];
  for (const std::uint32_t i : members) {
    const Primitive& p = primitives_[i];
    for_cells(p, [&](std::size_t c) {
      Cell& cl = g.cells[c];
      g.items[cl.end++] = i;
      cl.z_min = std::min(cl.z_min, static_cast<float>(p.z0));
      cl.z_max = std::max(cl.z_max, static_cast<float>(p.z1));
    });
  }
  return g;
}

void Scene::test_extra(const Vec3& o, const Vec3& d, std::span<const Primitive> extra, SceneHit& best) const {
  RayHit h;
  for (const Primitive& p : extra)
    if (intersect(p, o, d, kTMin, best.t, h)) best = {true, h.t, h.cos_incidence, p.reflectivity, -2, p.object};
}

void Scene::cast_grid(const Grid& g, const Vec3& o, const Vec3& d, SceneHit& best) const {
  if (g.cells.empty()) return;
  double t1 = best.t;
  // Above every primitive of the grid, a rising ray cannot hit anything more.
  if (d.z > 0.0) t1 = std::min(t1, (g.z_max - o.z) / d.z);
  if (t1 <= 0.0) return;
  double t0 = 0.0;
  const double gx1 = g.x0 + g.nx * g.cell, gy1 = g.y0 + g.ny * g.cell;
  if (std::abs(d.x) < kTiny) {
    if (o.x < g.x0 || o.x >= gx1) return;
  } else {
    double ta = (g.x0 - o.x) / d.x, tb = (gx1 - o.x) / d.x;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (std::abs(d.y) < kTiny) {
    if (o.y < g.y0 || o.y >= gy1) return;
  } else {
    double ta = (g.y0 - o.y) / d.y, tb = (gy1 - o.y) / d.y;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  if (t0 >= t1) return;
  const double inv_cell = 1.0 / g.cell;
  int ix = std::clamp(static_cast<int>(std::floor((o.x + d.x * t0 - g.x0) * inv_cell)), 0, g.nx - 1);
  int iy = std::clamp(static_cast<int>(std::floor((o.y + d.y * t0 - g.y0) * inv_cell)), 0, g.ny - 1);
  const int step_x = d.x > 0.0 ? 1 : -1, step_y = d.y > 0.0 ? 1 : -1;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double dt_x = std::abs(d.x) > kTiny ? g.cell / std::abs(d.x) : kInf;
  const double dt_y = std::abs(d.y) > kTiny ? g.cell / std::abs(d.y) : kInf;
  double next_x = std::abs(d.x) > kTiny ? (g.x0 + (ix + (step_x > 0 ? 1 : 0)) * g.cell - o.x) / d.x : kInf;
  double next_y = std::abs(d.y) > kTiny ? (g.y0 + (iy + (step_y > 0 ? 1 : 0)) * g.cell - o.y) / d.y : kInf;
  double t_in = t0;
  RayHit h;
  while (true) {
    const double t_out = std::min({next_x, next_y, t1});
    const Cell& c = g.cells[static_cast<std::size_t>(iy) * g.nx + ix];
    if (c.begin != c.end) {
      const double za = o.z + d.z * t_in, zb = o.z + d.z * t_out;
      if (std::min(za, zb) <= c.z_max && std::max(za, zb) >= c.z_min) {
        for (std::uint32_t k = c.begin; k < c.end; ++k) {
          const Primitive& p = primitives_[g.items[k]];
          if (intersect(p, o, d, kTMin, best.t, h))
            best = {true, h.t, h.cos_incidence, p.reflectivity, static_cast<std::int64_t>(g.items[k]), p.object};
        }
      }
    }
    if (best.t <= t_out || t_out >= t1) break;
    t_in = t_out;
    if (next_x < next_y) {
      ix += step_x;
      next_x += dt_x;
      if (ix < 0 || ix >= g.nx) break;
    } else {
      iy += step_y;
      next_y += dt_y;
      if (iy < 0 || iy >= g.ny) break;
    }
  }
}

SceneHit Scene::cast(const Vec3& o, const Vec3& d, double t_max, std::span<const Primitive> extra) const {
  SceneHit best;
  best.t = t_max;
  if (d.z < 0.0) {
    const double tg = -o.z / d.z;
    if (tg > kTMin && tg < best.t) best = {true, tg, -d.z, options_.ground_reflectivity, -1, kGroundObject};
  }
  if (!extra.empty()) test_extra(o, d, extra, best);
  cast_grid(low_, o, d, best);   // usually the nearest: walk it first so the tall grid gets a short ray
  cast_grid(high_, o, d, best);
  return best;
}

SceneHit Scene::cast_brute_force(const Vec3& o, const Vec3& d, double t_max, std::span<const Primitive> extra) const {
  SceneHit best;
  best.t = t_max;
  if (d.z < 0.0) {
    const double tg = -o.z / d.z;
    if (tg > kTMin && tg < best.t) best = {true, tg, -d.z, options_.ground_reflectivity, -1, kGroundObject};
  }
  test_extra(o, d, extra, best);
  RayHit h;
  for (std::size_t i = 0; i < primitives_.size(); ++i) {
    const Primitive& p = primitives_[i];
    if (intersect(p, o, d, kTMin, best.t, h))
      best = {true, h.t, h.cos_incidence, p.reflectivity, static_cast<std::int64_t>(i), p.object};
  }
  return best;
}

}  // namespace perennial::simulation
