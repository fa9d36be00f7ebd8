#pragma once
// The ray-casting scene: the ground plane z = 0 plus primitives indexed by uniform 2D grids over their
// footprints. A ray walks the cells it crosses (Amanatides-Woo DDA) in order, skips cells whose
// primitives lie entirely above or below it, and stops at the first cell holding the nearest hit.
// Two grids: low primitives (tops <= 2.5 m: cars, kerbs, bushes, posts) on a fine grid, walked only
// while the ray is below 2.5 m; tall ones (buildings, trees, street lights) on a coarser grid, walked
// only while the ray is below the tallest top. Rising rays thus leave the crowded low grid at once.
#include <cstdint>
#include <span>
#include <vector>

#include "perennial/simulation/primitives.hpp"

namespace perennial::simulation {

struct SceneHit {
  bool hit = false;
  double t = 0.0;                  ///< range along the unit direction [m]
  double cos_incidence = 1.0;
  float reflectivity = 0.0f;
  std::int64_t primitive = -1;     ///< index into primitives(); -1 = ground, -2 = an extra primitive
  std::uint32_t object = 0;
};

struct SceneOptions {
  double low_cell_m = 2.0;    ///< grid cell of the low primitives
  double high_cell_m = 8.0;   ///< grid cell of the tall primitives
  double split_height_m = 2.5;
  float ground_reflectivity = 0.12f;
};

class Scene {
 public:
  static constexpr std::uint32_t kGroundObject = 0xFFFFFFFFu;
  explicit Scene(std::vector<Primitive> primitives, const SceneOptions& options = {});

  /// Nearest hit of the ray o + t d (d unit), t in (0, t_max), against the ground, the indexed primitives
  /// and the `extra` ones (tested one by one: for the few moving objects).
  [[nodiscard]] SceneHit cast(const Vec3& o, const Vec3& d, double t_max,
                              std::span<const Primitive> extra = {}) const;
  /// The same answer by testing every primitive (reference for tests).
  [[nodiscard]] SceneHit cast_brute_force(const Vec3& o, const Vec3& d, double t_max,
                                          std::span<const Primitive> extra = {}) const;

  [[nodiscard]] const std::vector<Primitive>& primitives() const { return primitives_; }
  [[nodiscard]] double max_height() const;

 private:
  struct Cell {
    std::uint32_t begin = 0, end = 0;
    float z_min = 0.0f, z_max = 0.0f;
  };
  struct Grid {
    double cell = 1.0, x0 = 0.0, y0 = 0.0;
    int nx = 0, ny = 0;
    double z_max = 0.0;
    std::vector<Cell> cells;
    std::vector<std::uint32_t> items;  // primitive indices
  };
  Grid build_grid(const std::vector<std::uint32_t>& members, double cell) const;
  void cast_grid(const Grid& g, const Vec3& o, const Vec3& d, SceneHit& best) const;
  void test_extra(const Vec3& o, const Vec3& d, std::span<const Primitive> extra, SceneHit& best) const;

  std::vector<Primitive> primitives_;
  SceneOptions options_;
  Grid low_, high_;
};

}  // namespace perennial::simulation
