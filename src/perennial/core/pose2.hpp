#pragma once
// The one planar pose type of the project. Transforms are named by their frames:
// T_map_car maps a point given in the car frame into the map frame.
#include <cmath>
#include <numbers>

namespace perennial {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

/// Wraps an angle into (-pi, pi].
inline double normalize_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

/// SE(2) pose: position in metres, yaw in radians (counter-clockwise from the x axis).
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;

  /// this * p: a point of the child frame expressed in the parent frame.
  [[nodiscard]] Vec2 apply(Vec2 p) const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {x + c * p.x - s * p.y, y + s * p.x + c * p.y};
  }
  /// this * other (T_a_b * T_b_c = T_a_c).
  [[nodiscard]] Pose2 compose(const Pose2& o) const {
    const Vec2 t = apply({o.x, o.y});
    return {t.x, t.y, normalize_angle(yaw + o.yaw)};
  }
  [[nodiscard]] Pose2 inverse() const {
    const double c = std::cos(yaw), s = std::sin(yaw);
    return {-c * x - s * y, s * x - c * y, normalize_angle(-yaw)};
  }
};

/// Interpolates between two poses (linear in position, shortest arc in yaw); u in [0, 1].
inline Pose2 interpolate(const Pose2& a, const Pose2& b, double u) {
  return {a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), normalize_angle(a.yaw + u * normalize_angle(b.yaw - a.yaw))};
}

}  // namespace perennial
