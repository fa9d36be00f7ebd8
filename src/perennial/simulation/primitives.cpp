#include "perennial/simulation/primitives.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace perennial::simulation {

double material_reflectivity(Material m) {
  switch (m) {
    case Material::kAsphalt: return 0.12;
    case Material::kConcrete: return 0.35;
    case Material::kBrick: return 0.28;
    case Material::kBark: return 0.22;
    case Material::kFoliage: return 0.30;
    case Material::kMetal: return 0.45;
    case Material::kCarPaint: return 0.45;
    case Material::kGlass: return 0.06;
    case Material::kRubber: return 0.04;
    case Material::kClothes: return 0.30;
  }
  return 0.3;
}

Primitive Primitive::box(double cx, double cy, double yaw, double length, double width, double z0, double z1,
                         Material m, std::uint32_t object) {
  Primitive p;
  p.type = Type::kBox;
  p.material = m;
  p.reflectivity = static_cast<float>(material_reflectivity(m));
  p.object = object;
  p.cx = cx;
  p.cy = cy;
  p.cos_yaw = std::cos(yaw);
  p.sin_yaw = std::sin(yaw);
  p.hx = 0.5 * length;
  p.hy = 0.5 * width;
  p.z0 = z0;
  p.z1 = z1;
  return p;
}

Primitive Primitive::cylinder(double cx, double cy, double radius, double z0, double z1, Material m,
                              std::uint32_t object) {
  Primitive p = box(cx, cy, 0.0, 2 * radius, 2 * radius, z0, z1, m, object);
  p.type = Type::kCylinder;
  return p;
}

Primitive Primitive::ellipsoid(double cx, double cy, double radius, double z0, double z1, Material m,
                               std::uint32_t object) {
  Primitive p = box(cx, cy, 0.0, 2 * radius, 2 * radius, z0, z1, m, object);
  p.type = Type::kEllipsoid;
  return p;
}

void Primitive::bounds(double out[4]) const {
  double ex = hx, ey = hy;
  if (type == Type::kBox) {
    ex = std::abs(cos_yaw) * hx + std::abs(sin_yaw) * hy;
    ey = std::abs(sin_yaw) * hx + std::abs(cos_yaw) * hy;
  }
  out[0] = cx - ex;
  out[1] = cy - ey;
  out[2] = cx + ex;
  out[3] = cy + ey;
}

namespace {

bool intersect_box(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max, RayHit& hit) {
  const double fx = o.x - p.cx, fy = o.y - p.cy;
  const double lo[3] = {p.cos_yaw * fx + p.sin_yaw * fy, -p.sin_yaw * fx + p.cos_yaw * fy, o.z};
  const double ld[3] = {p.cos_yaw * d.x + p.sin_yaw * d.y, -p.sin_yaw * d.x + p.cos_yaw * d.y, d.z};
  const double mn[3] = {-p.hx, -p.hy, p.z0};
  const double mx[3] = {p.hx, p.hy, p.z1};
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(ld[i]) < 1e-15) {
      if (lo[i] < mn[i] || lo[i] > mx[i]) return false;
      continue;
    }
    const double inv = 1.0 / ld[i];
    double ta = (mn[i] - lo[i]) * inv, tb = (mx[i] - lo[i]) * inv;
    if (ta > tb) std::swap(ta, tb);
    if (ta > t_near) {
      t_near = ta;
      axis = i;
    }
    t_far = std::min(t_far, tb);
    if (t_near > t_far) return false;
  }
  double t = t_near;
  double cos_inc = std::abs(ld[axis]);
  if (t <= t_min) {  // origin inside: the far side
    t = t_far;
    cos_inc = 1.0;
  }
  if (t <= t_min || t >= t_max) return false;
  hit = {t, cos_inc};
  return true;
}

bool intersect_cylinder(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max, RayHit& hit) {
  const double fx = o.x - p.cx, fy = o.y - p.cy, r = p.hx;
  double best = t_max;
  double best_cos = 1.0;
  const double a = d.x * d.x + d.y * d.y;
  if (a > 1e-18) {
    const double b = fx * d.x + fy * d.y;
    const double c = fx * fx + fy * fy - r * r;
    const double disc = b * b - a * c;
    if (disc < 0.0) return false;  // the infinite cylinder is missed, so are its caps
    const double sq = std::sqrt(disc);
    for (const double t : {(-b - sq) / a, (-b + sq) / a}) {
      if (t <= t_min || t >= best) continue;
      const double z = o.z + t * d.z;
      if (z < p.z0 || z > p.z1) continue;
      best = t;
      best_cos = std::abs((fx + t * d.x) * d.x + (fy + t * d.y) * d.y) / r;
      break;
    }
  }
  if (std::abs(d.z) > 1e-15) {
    for (const double zp : {p.z0, p.z1}) {
      const double t = (zp - o.z) / d.z;
      if (t <= t_min || t >= best) continue;
      const double x = fx + t * d.x, y = fy + t * d.y;
      if (x * x + y * y > r * r) continue;
      best = t;
      best_cos = std::abs(d.z);
    }
  }
  if (best >= t_max) return false;
  hit = {best, std::min(1.0, best_cos)};
  return true;
}

bool intersect_ellipsoid(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max, RayHit& hit) {
  const double r = p.hx, rz = 0.5 * (p.z1 - p.z0), zc = 0.5 * (p.z0 + p.z1);
  const double k = r / rz;  // scaling z by k turns the ellipsoid into a sphere of radius r (t unchanged)
  const double ox = o.x - p.cx, oy = o.y - p.cy, oz = (o.z - zc) * k;
  const double dx = d.x, dy = d.y, dz = d.z * k;
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = ox * dx + oy * dy + oz * dz;
  const double c = ox * ox + oy * oy + oz * oz - r * r;
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double sq = std::sqrt(disc);
  double t = (-b - sq) / a;
  if (t <= t_min) t = (-b + sq) / a;
  if (t <= t_min || t >= t_max) return false;
  // Normal of the ellipsoid x^2/r^2 + y^2/r^2 + z^2/rz^2 = 1 at the hit point.
  const double px = ox + t * dx, py = oy + t * dy, pz = (o.z - zc) + t * d.z;
  const double nx = px / (r * r), ny = py / (r * r), nz = pz / (rz * rz);
  const double nn = std::sqrt(nx * nx + ny * ny + nz * nz);
  hit = {t, nn > 0.0 ? std::min(1.0, std::abs(nx * d.x + ny * d.y + nz * d.z) / nn) : 1.0};
  return true;
}

}  // namespace

bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max, RayHit& hit) {
  switch (p.type) {
    case Primitive::Type::kBox: return intersect_box(p, o, d, t_min, t_max, hit);
    case Primitive::Type::kCylinder: return intersect_cylinder(p, o, d, t_min, t_max, hit);
    case Primitive::Type::kEllipsoid: return intersect_ellipsoid(p, o, d, t_min, t_max, hit);
  }
  return false;
}

}  // namespace perennial::simulation
