#include "perennial/matching/likelihood_field.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "perennial/core/error.hpp"

namespace perennial::matching {

void LikelihoodFieldOptions::validate() const {
  if (occupied_threshold <= 50 || occupied_threshold > 100)
    throw OptionsError("likelihood field: occupied_threshold must be in (50, 100]");
  if (!(sigma_m > 0.0)) throw OptionsError("likelihood field: sigma_m must be > 0");
  if (!(max_distance_m > 0.0)) throw OptionsError("likelihood field: max_distance_m must be > 0");
}

void LikelihoodMatcherOptions::validate() const {
  field.validate();
  if (num_poses < 0) throw OptionsError("likelihood matcher: num_poses must be >= 0");
  if (!(min_sigma_xy_m > 0.0) || max_sigma_xy_m < min_sigma_xy_m)
    throw OptionsError("likelihood matcher: need 0 < min_sigma_xy_m <= max_sigma_xy_m");
  if (!(min_sigma_yaw_rad > 0.0) || max_sigma_yaw_rad < min_sigma_yaw_rad)
    throw OptionsError("likelihood matcher: need 0 < min_sigma_yaw_rad <= max_sigma_yaw_rad");
  if (sample_points < 1) throw OptionsError("likelihood matcher: sample_points must be >= 1");
  if (max_iterations < 0) throw OptionsError("likelihood matcher: max_iterations must be >= 0");
  if (!(max_shift_m > 0.0) || !(max_yaw_shift_rad > 0.0))
    throw OptionsError("likelihood matcher: max_shift_m and max_yaw_shift_rad must be > 0");
  if (!(effective_points >= 1.0)) throw OptionsError("likelihood matcher: effective_points must be >= 1");
}

namespace {

/// One line of the squared Euclidean distance transform (Felzenszwalb & Huttenlocher 2012): d[q] =
/// min_p (q - p)^2 + f[p], in O(n) through the lower envelope of the parabolas rooted at each p.
void distance_transform_1d(const std::vector<double>& f, std::vector<double>& d, std::vector<int>& v,
                           std::vector<double>& z) {
  const int n = static_cast<int>(f.size());
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  const auto at = [](auto& vec, int i) -> auto& { return vec[static_cast<std::size_t>(i)]; };
  for (int q = 1; q < n; ++q) {
    // f is finite, so s > z[0] = -inf and k never goes below 0.
    double s = 0.0;
    for (;;) {
      const int p = at(v, k);
      s = ((at(f, q) + q * q) - (at(f, p) + p * p)) / (2.0 * (q - p));
      if (s > at(z, k)) break;
      --k;
    }
    ++k;
    at(v, k) = q;
    at(z, k) = s;
    at(z, k + 1) = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (at(z, k + 1) < q) ++k;
    const int p = at(v, k);
    at(d, q) = (q - p) * (q - p) + at(f, p);
  }
}

}  // namespace

LikelihoodField::LikelihoodField(const map::SubMap& map, const LikelihoodFieldOptions& options)
    : origin_m_(map.origin_m()),
      resolution_(map.resolution()),
      inverse_resolution_(map.inverse_resolution()),
      width_(map.width()),
      height_(map.height()),
      max_distance_m_(options.max_distance_m) {
  options.validate();
  const auto w = static_cast<std::size_t>(width_), h = static_cast<std::size_t>(height_);
  field_.assign(w * h, 0.0F);
  distance_.assign(w * h, static_cast<float>(max_distance_m_));
  if (w == 0 || h == 0) return;
  // Squared distance in cells; "far" is any value beyond the cap (no infinities in the arithmetic).
  const double cap_cells = max_distance_m_ * inverse_resolution_ + 2.0;
  const double far = cap_cells * cap_cells + 1.0;
  std::vector<double> grid(w * h, far);
  for (std::size_t iy = 0; iy < h; ++iy)
    for (std::size_t ix = 0; ix < w; ++ix)
      if (map.occupancy(static_cast<std::int64_t>(ix), static_cast<std::int64_t>(iy)) >=
          options.occupied_threshold) {
        grid[iy * w + ix] = 0.0;
        ++obstacles_;
      }
  const std::size_t n = std::max(w, h);
  std::vector<double> f(n), d(n), z(n + 1);
  std::vector<int> v(n);
  // Columns, then rows (the transform is separable).
  f.resize(h);
  d.resize(h);
  for (std::size_t ix = 0; ix < w; ++ix) {
    for (std::size_t iy = 0; iy < h; ++iy) f[iy] = grid[iy * w + ix];
    distance_transform_1d(f, d, v, z);
    for (std::size_t iy = 0; iy < h; ++iy) grid[iy * w + ix] = std::min(d[iy], far);
  }
  f.resize(w);
  d.resize(w);
  const double two_sigma2 = 2.0 * options.sigma_m * options.sigma_m;
  // The squared distances are whole numbers of cells (squared): the field and the distance of each one
  // below the cap from a table, not an exp and a sqrt per cell (a whole map is a few million cells).
  const auto table_size = static_cast<std::size_t>(std::ceil(far)) + 1;
  std::vector<float> table_distance(table_size), table_field(table_size);
  for (std::size_t q = 0; q < table_size; ++q) {
    const double dist = std::min(std::sqrt(static_cast<double>(q)) * resolution_, max_distance_m_);
    table_distance[q] = static_cast<float>(dist);
    table_field[q] = dist >= max_distance_m_ ? 0.0F : static_cast<float>(std::exp(-dist * dist / two_sigma2));
  }
  for (std::size_t iy = 0; iy < h; ++iy) {
    for (std::size_t ix = 0; ix < w; ++ix) f[ix] = grid[iy * w + ix];
    distance_transform_1d(f, d, v, z);
    for (std::size_t ix = 0; ix < w; ++ix) {
      const auto q =
          static_cast<std::size_t>(std::min(std::llround(d[ix]), static_cast<long long>(table_size - 1)));
      distance_[iy * w + ix] = table_distance[q];
      field_[iy * w + ix] = table_field[q];
    }
  }
}

double LikelihoodField::distance_at(int ix, int iy) const {
  return distance_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) +
                   static_cast<std::size_t>(ix)];
}

bool LikelihoodField::covers(Vec2 center, double radius) const {
  if (field_.empty()) return false;
  return center.x - radius >= origin_m_.x && center.y - radius >= origin_m_.y &&
         center.x + radius <= origin_m_.x + width_ * resolution_ &&
         center.y + radius <= origin_m_.y + height_ * resolution_;
}

double likelihood_score(const LikelihoodField& field, std::span<const Point2f> points, const Pose2& pose) {
  if (points.empty()) return 0.0;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double sum = 0.0;
  for (const Point2f& p : points)
    sum += field.sample(pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y).value;
  return sum / static_cast<double>(points.size());
}

namespace {

struct Normal {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  double cost = 0.0;       // sum (1 - f)^2 over all points (outside: residual 1, no gradient)
  double value_sum = 0.0;  // sum f (the score times the points)
};

/// The normal equations of sum_i (1 - f(T p_i))^2 at `pose` (the scan-to-map step of Hector mapping,
/// on the likelihood field instead of the occupancy).
Normal normal_equations(const LikelihoodField& field, std::span<const Point2f> points, const Pose2& pose) {
  Normal n;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  for (const Point2f& p : points) {
    const double rx = c * p.x - s * p.y, ry = s * p.x + c * p.y;
    const LikelihoodField::Sample sm = field.sample(pose.x + rx, pose.y + ry);
    const double r = 1.0 - sm.value;
    n.cost += r * r;
    n.value_sum += sm.value;
    if (!sm.inside) continue;
    // d(1 - f)/d(x, y, yaw) = -(df/dx, df/dy, df/dx * -ry + df/dy * rx).
    const Eigen::Vector3d J(-sm.d_dx, -sm.d_dy, -(sm.d_dx * -ry + sm.d_dy * rx));
    n.H += J * J.transpose();
    n.g += J * r;
  }
  return n;
}

}  // namespace

double likelihood_score_thinned(const LikelihoodField& field, std::span<const Point2f> points,
                                const Pose2& pose, std::size_t max_points) {
  if (points.empty() || max_points == 0) return 0.0;
  const std::size_t k = std::min(max_points, points.size());
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const Point2f& p = points[i * points.size() / k];
    sum += field.sample(pose.x + c * p.x - s * p.y, pose.y + s * p.x + c * p.y).value;
  }
  return sum / static_cast<double>(k);
}

MatchResult refine_likelihood_field(const LikelihoodField& field, std::span<const Point2f> points,
                                    const Pose2& start, const Eigen::Matrix3d& no_fit_covariance,
                                    const LikelihoodMatcherOptions& o) {
  MatchResult m;
  m.pose = start;
  m.covariance = no_fit_covariance;
  if (points.empty() || field.empty()) return m;
  // Levenberg-Marquardt on all points (a step is kept only if it lowers the cost).
  Pose2 pose = start;
  Normal n = normal_equations(field, points, pose);
  double lambda = 1e-3;
  for (m.iterations = 0; m.iterations < o.max_iterations; ++m.iterations) {
    Eigen::Matrix3d A = n.H;
    A.diagonal() *= 1.0 + lambda;
    A.diagonal().array() += 1e-9;
    const Eigen::Vector3d delta = A.ldlt().solve(-n.g);
    if (!delta.allFinite()) break;
    const Pose2 trial{pose.x + delta(0), pose.y + delta(1), normalize_angle(pose.yaw + delta(2))};
    if (std::hypot(trial.x - start.x, trial.y - start.y) > o.max_shift_m ||
        std::abs(normalize_angle(trial.yaw - start.yaw)) > o.max_yaw_shift_rad)
      break;  // left the basin the start is in: keep what we have
    const Normal t = normal_equations(field, points, trial);
    if (t.cost < n.cost) {
      pose = trial;
      n = t;
      lambda = std::max(lambda * 0.3, 1e-7);
      if (std::hypot(delta(0), delta(1)) < o.converged_step_m && std::abs(delta(2)) < o.converged_step_rad) {
        m.refined = true;
        ++m.iterations;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > o.max_lambda) {
        m.refined = true;  // no step lowers the cost: at the minimum
        break;
      }
    }
  }
  m.pose = pose;
  // The mean field value at the pose: the cost's own samples (n.mean_value), no second pass.
  m.score = n.value_sum / static_cast<double>(points.size());
  m.points = points.size();
  m.accepted = m.score >= o.acceptance_score;

  // Covariance: residual variance times the inverse Hessian, the points counted as effective_points
  // independent ones; inverted through the eigen-decomposition with a relative floor so that a direction
  // the walls do not constrain (a corridor's axis) comes out uncertain rather than negative.
  const double count = static_cast<double>(points.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (n.H + n.H.transpose()));
  const Eigen::Vector3d l = es.eigenvalues();
  if (l.maxCoeff() > 0.0) {
    const double floor = 1e-9 * l.maxCoeff();
    const Eigen::Vector3d inv_l(1.0 / std::max(l(0), floor), 1.0 / std::max(l(1), floor),
                                1.0 / std::max(l(2), floor));
    const double sigma2 = std::max(n.cost / count, 1e-4);
    Eigen::Matrix3d cov = es.eigenvectors() * inv_l.asDiagonal() * es.eigenvectors().transpose() * sigma2 *
                          (count / o.effective_points);
    cov(0, 0) = std::max(cov(0, 0), o.min_sigma_xy_result_m * o.min_sigma_xy_result_m);
    cov(1, 1) = std::max(cov(1, 1), o.min_sigma_xy_result_m * o.min_sigma_xy_result_m);
    cov(2, 2) = std::max(cov(2, 2), o.min_sigma_yaw_result_rad * o.min_sigma_yaw_result_rad);
    m.covariance = cov;
  }
  return m;
}

MatchResult match_likelihood_field(const LikelihoodField& field, std::span<const Point2f> points,
                                   const Pose2& predicted, const Eigen::Matrix3d& predicted_covariance,
                                   const LikelihoodMatcherOptions& o, std::mt19937_64& rng) {
  o.validate();
  MatchResult m;
  m.pose = predicted;
  m.covariance = predicted_covariance;
  if (points.empty() || field.empty()) return m;

  // 1. Random poses around the prediction, scored on a thinned scan; the best one starts the refinement.
  std::vector<Point2f> thin;
  const std::size_t k = std::min(o.sample_points, points.size());
  thin.reserve(k);
  for (std::size_t i = 0; i < k; ++i) thin.push_back(points[i * points.size() / k]);
  const auto sigma = [&](int i, double lo, double hi) {
    return std::clamp(o.spread_scale * std::sqrt(std::max(predicted_covariance(i, i), 0.0)), lo, hi);
  };
  const double sx = sigma(0, o.min_sigma_xy_m, o.max_sigma_xy_m),
               sy = sigma(1, o.min_sigma_xy_m, o.max_sigma_xy_m);
  const double syaw = sigma(2, o.min_sigma_yaw_rad, o.max_sigma_yaw_rad);
  std::normal_distribution<double> n01(0.0, 1.0);
  const double predicted_score = likelihood_score(field, thin, predicted);
  Pose2 sampled = predicted;
  double sampled_score = -1.0;
  if (o.coarse_points > 0 && o.coarse_points < thin.size()) {
    // Coarse to fine: every pose on a few points, the most promising again on the sample points.
    std::vector<std::pair<double, Pose2>> coarse;
    coarse.reserve(static_cast<std::size_t>(o.num_poses));
    for (int i = 0; i < o.num_poses; ++i) {
      const Pose2 p{predicted.x + sx * n01(rng), predicted.y + sy * n01(rng),
                    normalize_angle(predicted.yaw + syaw * n01(rng))};
      coarse.emplace_back(likelihood_score_thinned(field, thin, p, o.coarse_points), p);
    }
    const std::size_t keep = std::min(o.coarse_keep, coarse.size());
    std::partial_sort(coarse.begin(), coarse.begin() + static_cast<std::ptrdiff_t>(keep), coarse.end(),
                      [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t i = 0; i < keep; ++i) {
      const double v = likelihood_score(field, thin, coarse[i].second);
      if (v > sampled_score) {
        sampled_score = v;
        sampled = coarse[i].second;
      }
    }
  } else {
    for (int i = 0; i < o.num_poses; ++i) {
      const Pose2 p{predicted.x + sx * n01(rng), predicted.y + sy * n01(rng),
                    normalize_angle(predicted.yaw + syaw * n01(rng))};
      const double v = likelihood_score(field, thin, p);
      if (v > sampled_score) {
        sampled_score = v;
        sampled = p;
      }
    }
  }
  // The prediction starts the refinement unless a sample is clearly better: along a corridor every sample
  // on its axis scores the same, and starting from the best of them would add the spread as noise.
  const Pose2 best = sampled_score > predicted_score + o.sample_margin ? sampled : predicted;

  // 2. and 3. Levenberg-Marquardt from there, the covariance of the fit.
  m = refine_likelihood_field(field, points, best, predicted_covariance, o);
  m.evaluations = o.num_poses + 1;
  return m;
}

}  // namespace perennial::matching
