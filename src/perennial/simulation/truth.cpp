#include "perennial/simulation/truth.hpp"

#include <cmath>
#include <numbers>
#include <variant>

namespace perennial::simulation {
namespace {

std::vector<Vec2> rectangle(Vec2 c, double yaw, double length, double width) {
  const double co = std::cos(yaw), si = std::sin(yaw);
  std::vector<Vec2> out;
  for (const auto& [u, v] : {std::pair{0.5, -0.5}, {0.5, 0.5}, {-0.5, 0.5}, {-0.5, -0.5}}) {
    const double x = u * length, y = v * width;
    out.push_back({c.x + co * x - si * y, c.y + si * x + co * y});
  }
  return out;
}

Footprint circle_footprint(std::string id, std::string kind, Vec2 c, double r) {
  Footprint f{std::move(id), std::move(kind), true, c, r, {}};
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 16;
    f.polygon.push_back({c.x + r * std::cos(a), c.y + r * std::sin(a)});
  }
  return f;
}

std::vector<Footprint> footprints(const World& world, double z_min, double z_max, bool fixed_only) {
  std::vector<Footprint> out;
  for (const Structure& s : world.structures) {
    if (fixed_only && !s.fixed) continue;
    for (const Shape& shape : s.shapes) {
      std::visit(
          [&](const auto& v) {
            if (v.z_max < z_min || v.z_min > z_max) return;
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, BoxShape>)
              out.push_back({s.id, to_string(s.kind), false, v.center, 0.0, rectangle(v.center, v.yaw, v.length, v.width)});
            else
              out.push_back(circle_footprint(s.id, to_string(s.kind), v.center, v.radius));
          },
          shape);
    }
  }
  return out;
}

}  // namespace

bool Footprint::contains(Vec2 p) const {
  if (circle) return std::hypot(p.x - center.x, p.y - center.y) <= radius;
  const std::size_t n = polygon.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = polygon[i];
    const Vec2& b = polygon[(i + 1) % n];
    if ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x) < 0.0) return false;
  }
  return true;
}

std::vector<Footprint> fixed_structure_footprints(const World& world, double z_min, double z_max) {
  return footprints(world, z_min, z_max, true);
}

std::vector<Footprint> structure_footprints(const World& world, double z_min, double z_max) {
  return footprints(world, z_min, z_max, false);
}

std::vector<Footprint> parked_vehicle_footprints(const DayPlan& plan) {
  std::vector<Footprint> out;
  for (const ParkedVehicle& p : plan.parked)
    out.push_back({p.space_id, p.body.cls == VehicleClass::kVan ? "van" : "car", false, p.body.center, 0.0,
                   rectangle(p.body.center, p.body.yaw, p.body.length, p.body.width)});
  return out;
}

}  // namespace perennial::simulation
