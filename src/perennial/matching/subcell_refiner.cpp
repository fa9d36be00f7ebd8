#include "perennial/matching/subcell_refiner.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace perennial::matching {
namespace {

/// floor(v) as an integer, exactly as static_cast<std::int64_t>(std::floor(v)) for |v| < 2^63, without the
/// libm call (the build targets generic x86-64, where floor is not an instruction): two per point.
inline std::int64_t floor_to_int(double v) {
  const auto t = static_cast<std::int64_t>(v);  // truncation toward zero
  return t - (static_cast<double>(t) > v ? 1 : 0);
}

struct Sample {
  double m = 0.5;      ///< interpolated occupancy in [0, 1]
  double du = 0.0;     ///< dM / d(cell x)
  double dv = 0.0;     ///< dM / d(cell y)
  bool fixed = false;  ///< nearest cell is fixed
  bool inside = false;
};

Sample sample(const map::SubMap& map, double u, double v) {
  // u, v in cells relative to the sub-map origin; cell centres sit at integer + 0.5.
  Sample s;
  const double x = u - 0.5, y = v - 0.5;
  const std::int64_t i = floor_to_int(x), j = floor_to_int(y);
  if (i < 0 || j < 0 || i + 1 >= map.width() || j + 1 >= map.height()) return s;
  const double a = x - static_cast<double>(i), b = y - static_cast<double>(j);
  const double m00 = map.occupancy(i, j) / 100.0, m10 = map.occupancy(i + 1, j) / 100.0;
  const double m01 = map.occupancy(i, j + 1) / 100.0, m11 = map.occupancy(i + 1, j + 1) / 100.0;
  s.m = (1 - b) * ((1 - a) * m00 + a * m10) + b * ((1 - a) * m01 + a * m11);
  s.du = (1 - b) * (m10 - m00) + b * (m11 - m01);
  s.dv = (1 - a) * (m01 - m00) + a * (m11 - m10);
  s.fixed = map.fixed(a < 0.5 ? i : i + 1, b < 0.5 ? j : j + 1);
  s.inside = true;
  return s;
}

}  // namespace

SubcellRefinement refine_subcell(const map::SubMap& map, std::span<const Point2f> points_car,
                                 const Pose2& start, double alpha, const SubcellRefinerOptions& options) {
  SubcellRefinement r;
  r.pose = start;
  const double inv = map.inverse_resolution();
  const double ox = static_cast<double>(map.origin().x), oy = static_cast<double>(map.origin().y);
  Eigen::Matrix3d H = Eigen::Matrix3d::Identity();
  double cost = 0.0, weight_sum = 0.0;
  Pose2 pose = start;
  for (r.iterations = 0; r.iterations < options.max_iterations; ++r.iterations) {
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    cost = 0.0;
    weight_sum = 0.0;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    for (const Point2f& p : points_car) {
      const double qx = pose.x + c * p.x - s * p.y, qy = pose.y + s * p.x + c * p.y;
      const Sample sm = sample(map, qx * inv - ox, qy * inv - oy);
      if (!sm.inside) continue;
      const double w = alpha > 0.0 && sm.fixed ? alpha : 1.0;
      const double dmx = sm.du * inv, dmy = sm.dv * inv;
      const Eigen::Vector3d J(dmx, dmy, dmx * (-s * p.x - c * p.y) + dmy * (c * p.x - s * p.y));
      const double residual = 1.0 - sm.m;
      H += w * J * J.transpose();
      g += w * J * residual;
      cost += w * residual * residual;
      weight_sum += w;
    }
    if (weight_sum <= 0.0 || H.determinant() < 1e-12) break;
    const Eigen::Vector3d delta = H.ldlt().solve(g);
    pose = Pose2{pose.x + delta(0), pose.y + delta(1), normalize_angle(pose.yaw + delta(2))};
    const double shift = std::hypot(pose.x - start.x, pose.y - start.y) * inv;
    if (shift > options.max_shift_cells ||
        std::abs(normalize_angle(pose.yaw - start.yaw)) > options.max_yaw_shift_rad) {
      pose = start;  // left the basin the lattice search found: keep the lattice pose
      r.converged = false;
      break;
    }
    // Converged when a step is under 1 % of a cell and 1e-4 rad: the bilinear patches make smaller steps
    // oscillate by sub-millimetre amounts without ever settling exactly.
    if (std::hypot(delta(0), delta(1)) * inv < 1e-2 && std::abs(delta(2)) < 1e-4) {
      r.converged = true;
      ++r.iterations;
      break;
    }
  }
  r.pose = pose;
  r.cost = weight_sum > 0.0 ? cost / weight_sum : 0.0;
  // Covariance: residual variance times the inverse information, with the points counted as
  // `effective_points` independent ones (the sum over all points would claim micrometres).
  // The inverse is taken through the eigen-decomposition with a relative floor: a determinant test is not
  // scale-free (at 0.05 m cells a scan along one wall passes it and the plain inverse is not positive
  // definite), and a direction the map does not constrain must come out uncertain, not negative.
  if (weight_sum > 0.0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (H + H.transpose()));
    const Eigen::Vector3d l = es.eigenvalues();
    if (l.maxCoeff() > 0.0) {
      const double floor = 1e-9 * l.maxCoeff();
      const Eigen::Vector3d inv_l(1.0 / std::max(l(0), floor), 1.0 / std::max(l(1), floor),
                                  1.0 / std::max(l(2), floor));
      const double sigma2 = std::max(r.cost, 1e-4);
      r.covariance = es.eigenvectors() * inv_l.asDiagonal() * es.eigenvectors().transpose() * sigma2 *
                     (weight_sum / std::max(options.effective_points, 1.0));
    }
  }
  return r;
}

}  // namespace perennial::matching
