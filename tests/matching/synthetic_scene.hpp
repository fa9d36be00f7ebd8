#pragma once
// A small 2D scene for matcher tests: walls (segments) and posts (circles), ray cast analytically, so a
// scan seen from any pose is known exactly.
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "perennial/core/occupancy_vector.hpp"

namespace perennial::testing {

struct Segment {
  Vec2 a, b;
};
struct Circle {
  Vec2 c;
  double r;
};

struct Scene {
  std::vector<Segment> walls;
  std::vector<Circle> posts;

  /// A parking-lot-like scene: a long building on each side, rows of car-sized boxes, posts.
  static Scene parking() {
    Scene s;
    s.walls.push_back({{-40, 18}, {40, 18}});
    s.walls.push_back({{-40, -18}, {40, -18}});
    s.walls.push_back({{-40, -18}, {-40, 18}});
    for (int i = -6; i <= 6; ++i) {
      if (i % 3 == 0) continue;
      for (double side : {-1.0, 1.0}) {
        const double x0 = i * 5.5, y0 = side * 6.0, w = 1.8, l = 4.4;
        const Vec2 p[4] = {{x0 - w / 2, y0 - l / 2}, {x0 + w / 2, y0 - l / 2}, {x0 + w / 2, y0 + l / 2}, {x0 - w / 2, y0 + l / 2}};
        for (int k = 0; k < 4; ++k) s.walls.push_back({p[k], p[(k + 1) % 4]});
      }
    }
    for (int i = -5; i <= 5; ++i) s.posts.push_back({{i * 7.0 + 1.3, 11.0}, 0.2});
    return s;
  }

  [[nodiscard]] std::optional<double> cast(Vec2 o, double angle, double max_range) const {
    const double dx = std::cos(angle), dy = std::sin(angle);
    double best = max_range;
    bool hit = false;
    for (const auto& w : walls) {
      const double ex = w.b.x - w.a.x, ey = w.b.y - w.a.y;
      const double den = dx * ey - dy * ex;
      if (std::abs(den) < 1e-12) continue;
      const double t = ((w.a.x - o.x) * ey - (w.a.y - o.y) * ex) / den;
      const double u = ((w.a.x - o.x) * dy - (w.a.y - o.y) * dx) / den;
      if (t > 0 && u >= 0 && u <= 1 && t < best) {
        best = t;
        hit = true;
      }
    }
    for (const auto& c : posts) {
      const double fx = o.x - c.c.x, fy = o.y - c.c.y;
      const double bq = fx * dx + fy * dy, cq = fx * fx + fy * fy - c.r * c.r, disc = bq * bq - cq;
      if (disc < 0) continue;
      const double t = -bq - std::sqrt(disc);
      if (t > 0 && t < best) {
        best = t;
        hit = true;
      }
    }
    return hit ? std::optional<double>(best) : std::nullopt;
  }

  /// A scan from T_map_car: `beams` rays over 360 deg, with range noise, as an occupancy vector.
  [[nodiscard]] OccupancyVector scan(const Pose2& T_map_car, int beams, double noise_sigma, std::mt19937_64& rng) const {
    std::normal_distribution<double> noise(0.0, noise_sigma);
    OccupancyVector v;
    for (int i = 0; i < beams; ++i) {
      const double a = 2.0 * M_PI * i / beams;
      const auto r = cast({T_map_car.x, T_map_car.y}, T_map_car.yaw + a, 60.0);
      if (!r) continue;
      const double rr = *r + noise(rng);
      v.points.push_back({static_cast<float>(rr * std::cos(a)), static_cast<float>(rr * std::sin(a))});
    }
    return v;
  }
};

}  // namespace perennial::testing
