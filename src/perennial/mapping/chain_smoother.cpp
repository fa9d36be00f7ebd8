#include "perennial/mapping/chain_smoother.hpp"

#include <fmt/format.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

#include "perennial/core/error.hpp"

namespace perennial::mapping {

void ChainSmootherOptions::validate() const {
  if (max_iterations < 1) throw OptionsError("chain smoother: max_iterations must be >= 1");
  if (!(tolerance_m > 0.0)) throw OptionsError("chain smoother: tolerance_m must be > 0");
  if (!(heading_prior_sigma_rad > 0.0))
    throw OptionsError("chain smoother: heading_prior_sigma_rad must be > 0 (inf = off)");
  if (!(scale_prior_sigma > 0.0)) throw OptionsError("chain smoother: scale_prior_sigma must be > 0");
}

namespace {

using Triplets = std::vector<Eigen::Triplet<double>>;

/// Accumulates J^T W J and J^T W r for residual blocks touching at most two frames.
class Normal {
 public:
  /// `scale`: one more unknown (the last), shared by every residual that passes a scale Jacobian.
  Normal(std::size_t frames, bool hold_first, bool scale) : hold_(hold_first), n_(frames) {
    const std::size_t unknowns = 3 * (frames - (hold_first ? 1 : 0)) + (scale ? 1 : 0);
    g_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(unknowns));
    scale_ = scale ? static_cast<int>(unknowns) - 1 : -1;
  }
  [[nodiscard]] int scale_offset() const { return scale_; }
  [[nodiscard]] std::size_t unknowns() const { return static_cast<std::size_t>(g_.size()); }
  /// Column offset of frame j, -1 when held.
  [[nodiscard]] int offset(std::size_t j) const {
    if (hold_ && j == 0) return -1;
    return static_cast<int>(3 * (j - (hold_ ? 1 : 0)));
  }
  /// Residual r (dim d) with Jacobians Ja (d x 3) on frame a and Jb on frame b (either may be npos) and,
  /// optionally, Js on the scale.
  template <int D>
  void add(const Eigen::Matrix<double, D, 1>& r, const Eigen::Matrix<double, D, D>& W, std::size_t a,
           const Eigen::Matrix<double, D, 3>& Ja, std::size_t b, const Eigen::Matrix<double, D, 3>& Jb,
           const Eigen::Matrix<double, D, 1>* Js = nullptr) {
    const int oa = a < n_ ? offset(a) : -1, ob = b < n_ ? offset(b) : -1;
    if (Js != nullptr && scale_ >= 0) {  // the scale column: its diagonal, gradient and cross terms
      const Eigen::Matrix<double, 1, D> JsW = Js->transpose() * W;
      t_.emplace_back(scale_, scale_, JsW * *Js);
      g_(scale_) += JsW * r;
      const auto cross = [&](int o, const Eigen::Matrix<double, D, 3>& J) {
        if (o < 0) return;
        const Eigen::Matrix<double, 1, 3> c = JsW * J;
        for (int k = 0; k < 3; ++k)
          if (c(k) != 0.0) {
            t_.emplace_back(scale_, o + k, c(k));
            t_.emplace_back(o + k, scale_, c(k));
          }
      };
      cross(oa, Ja);
      cross(ob, Jb);
    }
    const Eigen::Matrix<double, 3, D> JaW = Ja.transpose() * W;
    if (oa >= 0) {
      put(oa, oa, JaW * Ja);
      g_.segment<3>(oa) += JaW * r;
    }
    if (ob >= 0) {
      const Eigen::Matrix<double, 3, D> JbW = Jb.transpose() * W;
      put(ob, ob, JbW * Jb);
      g_.segment<3>(ob) += JbW * r;
      if (oa >= 0) {
        put(oa, ob, JaW * Jb);
        put(ob, oa, JbW * Ja);
      }
    }
  }
  /// Solves H dx = -g; empty when H is singular.
  std::optional<Eigen::VectorXd> solve() {
    Eigen::SparseMatrix<double> H(g_.size(), g_.size());
    H.setFromTriplets(t_.begin(), t_.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
    if (ldlt.info() != Eigen::Success) return std::nullopt;
    Eigen::VectorXd dx = ldlt.solve(-g_);
    if (ldlt.info() != Eigen::Success || !dx.allFinite()) return std::nullopt;
    return dx;
  }

 private:
  void put(int r0, int c0, const Eigen::Matrix3d& m) {
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        if (m(r, c) != 0.0) t_.emplace_back(r0 + r, c0 + c, m(r, c));
  }
  bool hold_;
  int scale_ = -1;
  std::size_t n_;
  Triplets t_;
  Eigen::VectorXd g_;
};

}  // namespace

ChainSmootherResult smooth_chain(std::span<const Pose2> initial, std::span<const double> stamps,
                                 std::span<const ChainLink> links,
                                 std::span<const std::optional<double>> headings,
                                 std::span<const ChainFix> fixes, Vec2 lever, bool hold_first,
                                 const ChainSmootherOptions& options) {
  options.validate();
  const std::size_t n = initial.size();
  if (n == 0 || stamps.size() != n || links.size() + 1 != n || (!headings.empty() && headings.size() != n))
    throw OptionsError(fmt::format("chain smoother: {} frames, {} stamps, {} links, {} headings do not fit",
                                   n, stamps.size(), links.size(), headings.size()));
  ChainSmootherResult res;
  res.poses.assign(initial.begin(), initial.end());
  if (n == 1 && hold_first) return res;
  constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  // Fixes bracketed by two frames: (frame index of the lower, interpolation factor).
  struct Bracket {
    std::size_t k, a;
    double u;
  };
  std::vector<Bracket> used;
  for (std::size_t k = 0; k < fixes.size(); ++k) {
    const double t = fixes[k].stamp;
    if (t < stamps.front() || t > stamps.back()) continue;
    const auto it = std::upper_bound(stamps.begin(), stamps.end(), t);
    std::size_t a = static_cast<std::size_t>(it - stamps.begin());
    a = a == 0 ? 0 : a - 1;
    if (a + 1 >= n) a = n >= 2 ? n - 2 : 0;
    const double dt = n >= 2 ? stamps[a + 1] - stamps[a] : 0.0;
    const double u = dt > 0.0 ? std::clamp((t - stamps[a]) / dt, 0.0, 1.0) : 0.0;
    if (!(fixes[k].variance > 0.0) || !std::isfinite(fixes[k].variance))
      throw OptionsError(fmt::format("chain smoother: fix {} has variance {}", k, fixes[k].variance));
    used.push_back({k, a, u});
  }
  res.fixes_used = used.size();
  const double w_head = std::isinf(options.heading_prior_sigma_rad)
                            ? 0.0
                            : 1.0 / (options.heading_prior_sigma_rad * options.heading_prior_sigma_rad);
  std::vector<Pose2>& P = res.poses;
  // The scale needs links of some length to be observable; with one frame there is none.
  const bool scaled = options.estimate_scale && n >= 2;
  double k = 0.0;  // the links' scale is 1 + k
  for (res.iterations = 1; res.iterations <= options.max_iterations; ++res.iterations) {
    Normal ne(n, hold_first, scaled);
    // Links: r = rel(P_a, P_b) - z, rel = (R_a^T (t_b - t_a), yaw_b - yaw_a).
    for (std::size_t j = 0; j + 1 < n; ++j) {
      const Pose2& A = P[j];
      const Pose2& B = P[j + 1];
      const double c = std::cos(A.yaw), s = std::sin(A.yaw), dx = B.x - A.x, dy = B.y - A.y;
      const ChainLink& z = links[j];
      const Eigen::Vector3d r(c * dx + s * dy - (1.0 + k) * z.T_prev_cur.x,
                              -s * dx + c * dy - (1.0 + k) * z.T_prev_cur.y,
                              normalize_angle(B.yaw - A.yaw - z.T_prev_cur.yaw));
      const Eigen::Vector3d Js(-z.T_prev_cur.x, -z.T_prev_cur.y, 0.0);
      Eigen::Matrix3d Ja, Jb;
      Ja << -c, -s, -s * dx + c * dy, s, -c, -c * dx - s * dy, 0, 0, -1;
      Jb << c, s, 0, -s, c, 0, 0, 0, 1;
      const Eigen::Matrix3d W = z.sigma.cwiseProduct(z.sigma).cwiseInverse().asDiagonal();
      ne.add<3>(r, W, j, Ja, j + 1, Jb, scaled ? &Js : nullptr);
    }
    // Fixes: antenna of the interpolated pose, A(P) = t + R(yaw) lever.
    for (const Bracket& b : used) {
      const Pose2& A = P[b.a];
      const Pose2& B = n >= 2 ? P[b.a + 1] : P[b.a];
      const double yaw = A.yaw + b.u * normalize_angle(B.yaw - A.yaw);
      const double c = std::cos(yaw), s = std::sin(yaw);
      const Eigen::Vector2d ant((1.0 - b.u) * A.x + b.u * B.x + c * lever.x - s * lever.y,
                                (1.0 - b.u) * A.y + b.u * B.y + s * lever.x + c * lever.y);
      const Eigen::Vector2d r = ant - Eigen::Vector2d(fixes[b.k].antenna.x, fixes[b.k].antenna.y);
      const Eigen::Vector2d dyaw(-s * lever.x - c * lever.y, c * lever.x - s * lever.y);
      Eigen::Matrix<double, 2, 3> J0, J1;
      J0 << 1, 0, dyaw(0), 0, 1, dyaw(1);
      J1 = J0;
      J0 *= 1.0 - b.u;
      J1 *= b.u;
      const Eigen::Matrix2d W = Eigen::Matrix2d::Identity() / fixes[b.k].variance;
      ne.add<2>(r, W, b.a, J0, n >= 2 ? b.a + 1 : kNone, J1);
    }
    // Weak heading springs; and, with no fix and no held frame, a weak position spring on the first frame
    // (only fixes the gauge).
    for (std::size_t j = 0; j < n; ++j) {
      if (w_head > 0.0 && !headings.empty() && headings[j]) {
        const Eigen::Matrix<double, 1, 1> r(normalize_angle(P[j].yaw - *headings[j]));
        const Eigen::Matrix<double, 1, 1> W(w_head);
        const Eigen::Matrix<double, 1, 3> J(0, 0, 1);
        ne.add<1>(r, W, j, J, kNone, J);
      }
    }
    if (used.empty() && !hold_first) {
      const Eigen::Vector2d r(P[0].x - initial[0].x, P[0].y - initial[0].y);
      Eigen::Matrix<double, 2, 3> J;
      J << 1, 0, 0, 0, 1, 0;
      ne.add<2>(r, Eigen::Matrix2d::Identity() * 1e-2, 0, J, kNone, J);
      if (w_head == 0.0 || headings.empty()) {
        const Eigen::Matrix<double, 1, 1> ry(normalize_angle(P[0].yaw - initial[0].yaw));
        const Eigen::Matrix<double, 1, 3> Jy(0, 0, 1);
        ne.add<1>(ry, Eigen::Matrix<double, 1, 1>(1.0), 0, Jy, kNone, Jy);
      }
    }
    if (scaled) {  // the scale's prior spring, on the scale column alone
      const Eigen::Matrix<double, 1, 1> r(k),
          W(1.0 / (options.scale_prior_sigma * options.scale_prior_sigma)), Js(1.0);
      const Eigen::Matrix<double, 1, 3> none = Eigen::Matrix<double, 1, 3>::Zero();
      ne.add<1>(r, W, kNone, none, kNone, none, &Js);
    }
    const std::optional<Eigen::VectorXd> dx = ne.solve();
    if (!dx) break;  // singular (e.g. one frame, no fix): keep the guess
    double moved = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const int o = ne.offset(j);
      if (o < 0) continue;
      P[j] = Pose2{P[j].x + (*dx)(o), P[j].y + (*dx)(o + 1), normalize_angle(P[j].yaw + (*dx)(o + 2))};
      moved = std::max(moved, std::hypot((*dx)(o), (*dx)(o + 1)));
    }
    if (scaled) k += (*dx)(ne.scale_offset());
    if (moved < options.tolerance_m) break;
  }
  res.iterations = std::min(res.iterations, options.max_iterations);
  res.scale = 1.0 + k;
  double sse = 0.0;
  for (const Bracket& b : used) {
    const Pose2& A = P[b.a];
    const Pose2& B = n >= 2 ? P[b.a + 1] : P[b.a];
    const double yaw = A.yaw + b.u * normalize_angle(B.yaw - A.yaw);
    const Vec2 ant{(1.0 - b.u) * A.x + b.u * B.x + std::cos(yaw) * lever.x - std::sin(yaw) * lever.y,
                   (1.0 - b.u) * A.y + b.u * B.y + std::sin(yaw) * lever.x + std::cos(yaw) * lever.y};
    sse += (ant.x - fixes[b.k].antenna.x) * (ant.x - fixes[b.k].antenna.x) +
           (ant.y - fixes[b.k].antenna.y) * (ant.y - fixes[b.k].antenna.y);
  }
  if (!used.empty()) res.rms_fix_residual_m = std::sqrt(sse / static_cast<double>(used.size()));
  return res;
}

}  // namespace perennial::mapping
