#pragma once
// The 3D shapes the simulated world is made of (ground plane z = 0 aside) and their analytic ray
// intersections: vertical-axis oriented boxes, vertical cylinders and vertical-axis ellipsoids
// (tree canopies). All in the local ENU frame [m].
#include <cstdint>

namespace perennial::simulation {

struct Vec3 {
  double x = 0.0, y = 0.0, z = 0.0;
};

/// What a surface is made of: sets its diffuse reflectivity (0..1) for the LiDAR return model.
enum class Material : std::uint8_t { kAsphalt, kConcrete, kBrick, kBark, kFoliage, kMetal, kCarPaint, kGlass, kRubber, kClothes };
double material_reflectivity(Material m);

struct Primitive {
  enum class Type : std::uint8_t { kBox, kCylinder, kEllipsoid };
  Type type = Type::kBox;
  Material material = Material::kConcrete;
  float reflectivity = 0.3f;  ///< diffuse reflectivity 0..1 (defaults from the material)
  std::uint32_t object = 0;   ///< id of the object the primitive belongs to (structure, car, ...)
  double cx = 0.0, cy = 0.0;  ///< footprint centre
  double cos_yaw = 1.0, sin_yaw = 0.0;  ///< box orientation (its local x axis)
  double hx = 0.0, hy = 0.0;  ///< box half length / half width; radius (hx) for cylinders and ellipsoids
  double z0 = 0.0, z1 = 0.0;  ///< vertical extent (an ellipsoid spans [z0, z1], its centre halfway)

  static Primitive box(double cx, double cy, double yaw, double length, double width, double z0, double z1,
                       Material m, std::uint32_t object);
  static Primitive cylinder(double cx, double cy, double radius, double z0, double z1, Material m, std::uint32_t object);
  static Primitive ellipsoid(double cx, double cy, double radius, double z0, double z1, Material m, std::uint32_t object);
  /// Axis-aligned footprint bounds [min_x, min_y, max_x, max_y].
  void bounds(double out[4]) const;
};

/// A ray hit: parameter t along the (unit) direction [m] and |cos| of the incidence angle.
struct RayHit {
  double t = 0.0;
  double cos_incidence = 1.0;
};

/// Nearest intersection with t in (t_min, t_max); d must be a unit vector. Returns false if none.
/// A ray that starts inside a box hits its far side (the scene never puts the sensor inside an object).
bool intersect(const Primitive& p, const Vec3& o, const Vec3& d, double t_min, double t_max, RayHit& hit);

}  // namespace perennial::simulation
