// The elastic chain (chain_smoother.hpp): recovers the true poses from a displaced guess with exact links
// and fixes (checks the Gauss-Newton Jacobians), averages noisy fixes better than the fixes themselves,
// holds the first frame when asked, rejects inputs that do not fit.
#include "perennial/mapping/chain_smoother.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "perennial/core/error.hpp"

namespace perennial::mapping {
namespace {

struct Path {
  std::vector<Pose2> truth;
  std::vector<double> stamps;
  std::vector<ChainLink> links;
  std::vector<ChainFix> fixes;
};

constexpr Vec2 kLever{1.0, 0.2};

/// A curved drive of n frames at 10 Hz; fixes of the antenna at 1 Hz with white noise of `noise` [m].
Path make_path(int n, double noise, std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0.0, 1.0);
  Path p;
  Pose2 x{5.0, -3.0, 0.3};
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      const Pose2 step{0.45, 0.0, 0.02 * std::sin(0.05 * i)};
      p.links.push_back({step, {0.002, 0.002, 5e-5}});
      x = x.compose(step);
    }
    p.truth.push_back(x);
    p.stamps.push_back(100.0 + 0.1 * i);
  }
  for (double t = 100.05; t < p.stamps.back(); t += 1.0) {
    const auto i = static_cast<std::size_t>((t - 100.0) / 0.1);
    const double u = (t - p.stamps[i]) / 0.1;
    const Pose2& a = p.truth[i];
    const Pose2& b = p.truth[i + 1];
    const Pose2 q{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.yaw + u * normalize_angle(b.yaw - a.yaw)};
    const Vec2 ant = q.apply(kLever);
    p.fixes.push_back(
        {t, {ant.x + noise * n01(rng), ant.y + noise * n01(rng)}, std::max(noise * noise, 1e-6)});
  }
  return p;
}

double mean_error(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += std::hypot(a[i].x - b[i].x, a[i].y - b[i].y);
  return s / static_cast<double>(a.size());
}

TEST(ChainSmootherTest, ExactLinksAndFixesGiveTheTruthFromADisplacedGuess) {
  std::mt19937_64 rng(3);
  const Path p = make_path(120, 0.0, rng);
  std::vector<Pose2> guess;
  const Pose2 off{0.6, -0.4, 0.05};  // a wrong start pose carried along the chain
  for (const Pose2& t : p.truth) guess.push_back(off.compose(t));
  const ChainSmootherResult r = smooth_chain(guess, p.stamps, p.links, {}, p.fixes, kLever, false);
  ASSERT_EQ(r.poses.size(), p.truth.size());
  EXPECT_EQ(r.fixes_used, p.fixes.size());
  EXPECT_LT(mean_error(r.poses, p.truth), 1e-4);
  for (std::size_t i = 0; i < r.poses.size(); ++i)
    EXPECT_NEAR(normalize_angle(r.poses[i].yaw - p.truth[i].yaw), 0.0, 1e-5);
  EXPECT_LT(r.rms_fix_residual_m, 1e-4);
}

TEST(ChainSmootherTest, AveragesNoisyFixes) {
  std::mt19937_64 rng(7);
  const Path p = make_path(200, 0.02, rng);
  const ChainSmootherResult r = smooth_chain(p.truth, p.stamps, p.links, {}, p.fixes, kLever, false);
  double fix_err = 0.0;
  for (std::size_t k = 0; k < p.fixes.size(); ++k) {
    const auto i = static_cast<std::size_t>((p.fixes[k].stamp - 100.0) / 0.1);
    const Vec2 ant = p.truth[i].apply(kLever);  // within 5 cm of the true antenna at the fix stamp
    fix_err += std::hypot(p.fixes[k].antenna.x - ant.x, p.fixes[k].antenna.y - ant.y);
  }
  fix_err /= static_cast<double>(p.fixes.size());
  EXPECT_LT(mean_error(r.poses, p.truth), 0.5 * 0.02);  // 20 fixes of 2 cm on a stiff chain
  EXPECT_GT(fix_err, 0.015);
}

TEST(ChainSmootherTest, HeldFirstFrameDoesNotMove) {
  std::mt19937_64 rng(9);
  const Path p = make_path(60, 0.01, rng);
  std::vector<Pose2> guess = p.truth;
  guess[0] = Pose2{guess[0].x + 0.05, guess[0].y, guess[0].yaw};
  const ChainSmootherResult r = smooth_chain(guess, p.stamps, p.links, {}, p.fixes, kLever, true);
  EXPECT_DOUBLE_EQ(r.poses[0].x, guess[0].x);
  EXPECT_DOUBLE_EQ(r.poses[0].y, guess[0].y);
  // The stiff links spread the held offset: the next frames stay close to the held one's displacement.
  EXPECT_GT(r.poses[1].x - p.truth[1].x, 0.02);
}

TEST(ChainSmootherTest, EstimatesTheScaleOfAShortChain) {
  // Links 1 % short (a range or wheel-scale bias) and fixes of 2 cm noise: with the scale unknown it is
  // found and the stiff chain averages the fixes; without it the chain bends between the fixes to meet
  // them and keeps several centimetres of error.
  std::mt19937_64 rng(5);
  Path p = make_path(300, 0.02, rng);
  for (ChainLink& l : p.links)
    l.T_prev_cur = Pose2{0.99 * l.T_prev_cur.x, 0.99 * l.T_prev_cur.y, l.T_prev_cur.yaw};
  std::vector<Pose2> guess{p.truth.front()};
  for (const ChainLink& l : p.links) guess.push_back(guess.back().compose(l.T_prev_cur));
  ChainSmootherOptions o;
  const ChainSmootherResult plain = smooth_chain(guess, p.stamps, p.links, {}, p.fixes, kLever, false, o);
  o.estimate_scale = true;
  const ChainSmootherResult scaled = smooth_chain(guess, p.stamps, p.links, {}, p.fixes, kLever, false, o);
  EXPECT_DOUBLE_EQ(plain.scale, 1.0);
  EXPECT_NEAR(scaled.scale, 1.0 / 0.99, 1e-3);
  EXPECT_LT(mean_error(scaled.poses, p.truth), 0.5 * 0.02);
  EXPECT_GT(mean_error(plain.poses, p.truth), 3.0 * mean_error(scaled.poses, p.truth));
}

TEST(ChainSmootherTest, BadInputThrows) {
  const std::vector<Pose2> two(2);
  const std::vector<double> stamps{0.0, 1.0};
  EXPECT_THROW((void)smooth_chain(two, stamps, {}, {}, {}, {}, false), OptionsError);
  const std::vector<ChainLink> link(1);
  const std::vector<ChainFix> bad{{0.5, {0, 0}, 0.0}};
  EXPECT_THROW((void)smooth_chain(two, stamps, link, {}, bad, {}, false), OptionsError);
  ChainSmootherOptions o;
  o.max_iterations = 0;
  EXPECT_THROW((void)smooth_chain(two, stamps, link, {}, {}, {}, false, o), OptionsError);
  o = {};
  o.scale_prior_sigma = 0.0;
  EXPECT_THROW((void)smooth_chain(two, stamps, link, {}, {}, {}, false, o), OptionsError);
}

}  // namespace
}  // namespace perennial::mapping
