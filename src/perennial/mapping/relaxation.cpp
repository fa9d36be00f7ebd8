#include "perennial/mapping/relaxation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::mapping {

void RelaxationOptions::validate() const {
  if (max_iterations < 1) throw OptionsError("relaxation: max_iterations must be >= 1");
  if (!(tolerance_m > 0.0)) throw OptionsError("relaxation: tolerance_m must be > 0");
  if (!(chain_yaw_sigma_rad > 0.0))
    throw OptionsError("relaxation: chain_yaw_sigma_rad must be > 0 (inf = off)");
}

namespace {

struct Weighted {
  Vec2 centroid{};
  double mass = 0.0;
};

Weighted centroid_of(std::span<const Vec2> p, std::span<const double> w) {
  Weighted c;
  for (std::size_t j = 0; j < p.size(); ++j) {
    c.centroid.x += w[j] * p[j].x;
    c.centroid.y += w[j] * p[j].y;
    c.mass += w[j];
  }
  c.centroid.x /= c.mass;
  c.centroid.y /= c.mass;
  return c;
}

void check_inputs(std::size_t n, std::size_t m, std::span<const double> w, const char* what) {
  if (n == 0 || n != m || n != w.size())
    throw OptionsError(fmt::format("{}: need as many frames, GPS points and weights (>= 1), got {}, {}, {}",
                                   what, n, m, w.size()));
  for (std::size_t j = 0; j < w.size(); ++j)
    if (!std::isfinite(w[j]) || !(w[j] > 0.0))
      throw OptionsError(
          fmt::format("{}: weight/variance {} of frame {} is not positive and finite", what, w[j], j));
}

}  // namespace

double alignment_energy(const Pose2& T, std::span<const Vec2> a, std::span<const Vec2> b,
                        std::span<const double> weights) {
  double e = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const Vec2 q = T.apply(a[j]);
    e += 0.5 * weights[j] * ((b[j].x - q.x) * (b[j].x - q.x) + (b[j].y - q.y) * (b[j].y - q.y));
  }
  return e;
}

Pose2 weighted_rigid_alignment(std::span<const Vec2> a, std::span<const Vec2> b,
                               std::span<const double> weights) {
  check_inputs(a.size(), b.size(), weights, "weighted_rigid_alignment");
  const Weighted ca = centroid_of(a, weights), cb = centroid_of(b, weights);
  // Cross-covariance of the centred points: the optimal angle is atan2(sum w (a' x b'), sum w (a' . b')).
  double s_dot = 0.0, s_cross = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double ax = a[j].x - ca.centroid.x, ay = a[j].y - ca.centroid.y;
    const double bx = b[j].x - cb.centroid.x, by = b[j].y - cb.centroid.y;
    s_dot += weights[j] * (ax * bx + ay * by);
    s_cross += weights[j] * (ax * by - ay * bx);
  }
  const double yaw = (s_dot == 0.0 && s_cross == 0.0) ? 0.0 : std::atan2(s_cross, s_dot);
  const double c = std::cos(yaw), s = std::sin(yaw);
  // t = cb - R ca
  return {cb.centroid.x - (c * ca.centroid.x - s * ca.centroid.y),
          cb.centroid.y - (s * ca.centroid.x + c * ca.centroid.y), normalize_angle(yaw)};
}

RelaxationResult relax_chain(std::span<const Pose2> frames, std::span<const Vec2> gps,
                             std::span<const double> variances, const RelaxationOptions& options) {
  options.validate();
  std::vector<double> w(variances.size());
  for (std::size_t j = 0; j < variances.size(); ++j) w[j] = 1.0 / variances[j];
  check_inputs(frames.size(), gps.size(), w, "relax_chain");
  const double yaw_stiffness = std::isinf(options.chain_yaw_sigma_rad)
                                   ? 0.0
                                   : 1.0 / (options.chain_yaw_sigma_rad * options.chain_yaw_sigma_rad);

  std::vector<Vec2> start(frames.size());
  for (std::size_t j = 0; j < frames.size(); ++j) start[j] = {frames[j].x, frames[j].y};

  RelaxationResult r;
  r.initial_energy = alignment_energy({}, start, gps, w);
  Pose2 T;  // accumulated rigid motion of the chain
  std::vector<Vec2> q = start;
  for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
    // Forces on each frame and their resultant / torque about the chain's centre of mass.
    const Weighted c = centroid_of(q, w);
    double fx = 0.0, fy = 0.0, torque = 0.0, along = 0.0;
    for (std::size_t j = 0; j < q.size(); ++j) {
      const double Fx = w[j] * (gps[j].x - q[j].x), Fy = w[j] * (gps[j].y - q[j].y);
      const double rx = q[j].x - c.centroid.x, ry = q[j].y - c.centroid.y;
      fx += Fx;
      fy += Fy;
      torque += rx * Fy - ry * Fx;
      along += w[j] * (rx * rx + ry * ry) + (rx * Fx + ry * Fy);  // sum w r . (g - c_g)
    }
    // The rigid body's response: translate by F / m (where the resultant vanishes) and turn about the centre
    // of mass to the angle where the springs' torque vanishes, atan2(sum w r x g', sum w r . g'); the yaw
    // spring (small-angle) pulls the accumulated turn back toward 0. Without it one step reaches the rest
    // position; with it the iteration converges geometrically.
    torque -= yaw_stiffness * T.yaw;
    const double denom = along + yaw_stiffness;
    const double dyaw = (torque == 0.0 && denom == 0.0) ? 0.0 : std::atan2(torque, denom);
    const Pose2 step_about_c{c.centroid.x + fx / c.mass, c.centroid.y + fy / c.mass, dyaw};
    const Pose2 step = step_about_c.compose(Pose2{-c.centroid.x, -c.centroid.y, 0.0});
    T = step.compose(T);
    double moved = 0.0;
    for (std::size_t j = 0; j < q.size(); ++j) {
      const Vec2 n = step.apply(q[j]);
      moved = std::max(moved, std::hypot(n.x - q[j].x, n.y - q[j].y));
      q[j] = n;
    }
    if (moved < options.tolerance_m) {
      r.converged = true;
      break;
    }
  }
  r.iterations = std::min(r.iterations, options.max_iterations);
  r.correction = T;
  r.poses.reserve(frames.size());
  for (const Pose2& f : frames) r.poses.push_back(T.compose(f));
  r.final_energy = alignment_energy(T, start, gps, w);
  double wsum = 0.0;
  for (double x : w) wsum += x;
  r.rms_residual_m = std::sqrt(2.0 * r.final_energy / wsum);
  return r;
}

}  // namespace perennial::mapping
