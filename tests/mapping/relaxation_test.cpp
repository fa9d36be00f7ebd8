// The relaxation of the map-frame chain toward the GPS path (paper section IV) against the closed-form
// weighted 2D rigid alignment (Umeyama without scale).
#include "perennial/mapping/relaxation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "perennial/core/error.hpp"

namespace perennial::mapping {
namespace {

struct Case {
  std::vector<Pose2> chain;
  std::vector<Vec2> gps;
  std::vector<double> var;
};

/// A curved chain of n frames, the GPS path = a rigid motion of it plus noise of per-frame sigma.
Case make_case(std::mt19937_64& rng, int n, const Pose2& T, double noise) {
  std::uniform_real_distribution<double> sig(0.005, 0.05);
  std::normal_distribution<double> n01(0.0, 1.0);
  Case c;
  Pose2 p{3.0, -2.0, 0.4};
  for (int i = 0; i < n; ++i) {
    p = p.compose({0.3 + 0.05 * n01(rng), 0.01 * n01(rng), 0.03 + 0.02 * n01(rng)});
    c.chain.push_back(p);
    const double s = sig(rng);
    const Vec2 g = T.apply({p.x, p.y});
    c.gps.push_back({g.x + noise * s * n01(rng), g.y + noise * s * n01(rng)});
    c.var.push_back(s * s);
  }
  return c;
}

std::vector<Vec2> positions(const std::vector<Pose2>& p) {
  std::vector<Vec2> out;
  for (const auto& x : p) out.push_back({x.x, x.y});
  return out;
}

std::vector<double> weights(const std::vector<double>& var) {
  std::vector<double> w;
  for (double v : var) w.push_back(1.0 / v);
  return w;
}

RelaxationOptions pure() {
  RelaxationOptions o;
  o.chain_yaw_sigma_rad = std::numeric_limits<double>::infinity();
  return o;
}

TEST(RelaxationTest, ClosedFormRecoversAKnownTransformExactly) {
  std::mt19937_64 rng(1);
  const Pose2 T{0.7, -0.3, 0.05};
  const Case c = make_case(rng, 20, T, 0.0);
  const Pose2 e = weighted_rigid_alignment(positions(c.chain), c.gps, weights(c.var));
  EXPECT_NEAR(e.x, T.x, 1e-9);
  EXPECT_NEAR(e.y, T.y, 1e-9);
  EXPECT_NEAR(e.yaw, T.yaw, 1e-12);
}

TEST(RelaxationTest, ConvergesToTheClosedFormWeightedAlignment) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 T{0.5 * u(rng), 0.5 * u(rng), 0.2 * u(rng)};
    const Case c = make_case(rng, 2 + trial % 19, T, 1.0);
    const RelaxationResult r = relax_chain(c.chain, c.gps, c.var, pure());
    const Pose2 ref = weighted_rigid_alignment(positions(c.chain), c.gps, weights(c.var));
    ASSERT_TRUE(r.converged) << "trial " << trial;
    EXPECT_NEAR(r.correction.x, ref.x, 1e-6) << "trial " << trial;
    EXPECT_NEAR(r.correction.y, ref.y, 1e-6) << "trial " << trial;
    EXPECT_NEAR(r.correction.yaw, ref.yaw, 1e-7) << "trial " << trial;
    // The rest position is the minimum of the energy: any small rigid perturbation raises it.
    const double e0 = alignment_energy(r.correction, positions(c.chain), c.gps, weights(c.var));
    EXPECT_NEAR(e0, r.final_energy, 1e-9 * (1.0 + e0));
    EXPECT_LE(r.final_energy, r.initial_energy + 1e-12);
    for (const Pose2& d : {Pose2{1e-3, 0, 0}, Pose2{0, -1e-3, 0}, Pose2{0, 0, 1e-4}})
      EXPECT_GT(alignment_energy(d.compose(r.correction), positions(c.chain), c.gps, weights(c.var)), e0);
    // The chain stays rigid: relative poses unchanged.
    for (std::size_t j = 1; j < c.chain.size(); ++j) {
      const Pose2 a = c.chain[j - 1].inverse().compose(c.chain[j]);
      const Pose2 b = r.poses[j - 1].inverse().compose(r.poses[j]);
      EXPECT_NEAR(a.x, b.x, 1e-9);
      EXPECT_NEAR(a.y, b.y, 1e-9);
      EXPECT_NEAR(a.yaw, b.yaw, 1e-12);
    }
  }
}

TEST(RelaxationTest, HeavierFramesPullHarder) {
  // Two frames, one GPS point 1 cm off each: the chain ends nearer the point with the smaller variance.
  const std::vector<Pose2> chain{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Vec2> gps{{0, 0.01}, {1, -0.01}};
  const std::vector<double> var{1e-6, 1e-4};
  const RelaxationResult r = relax_chain(chain, gps, var, pure());
  EXPECT_LT(std::hypot(r.poses[0].x - gps[0].x, r.poses[0].y - gps[0].y),
            std::hypot(r.poses[1].x - gps[1].x, r.poses[1].y - gps[1].y));
}

TEST(RelaxationTest, YawSpringKeepsTheHeadingOfAStandingChain) {
  // Frames all at one point (car standing): the GPS noise exerts no torque lever; only a translation.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 0.01);
  std::vector<Pose2> chain(10, Pose2{2.0, 1.0, 0.3});
  std::vector<Vec2> gps;
  for (int i = 0; i < 10; ++i) gps.push_back({2.0 + 0.05 + n(rng), 1.0 + n(rng)});
  const std::vector<double> var(10, 1e-4);
  const RelaxationResult r = relax_chain(chain, gps, var);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.correction.yaw, 0.0, 1e-9);
  double mx = 0;
  for (const Vec2& g : gps) mx += g.x / 10.0;
  EXPECT_NEAR(r.poses[0].x, mx, 1e-6);
}

TEST(RelaxationTest, YawSpringShrinksTheTurnOfAShortChain) {
  std::mt19937_64 rng(5);
  const Case c = make_case(rng, 5, {0.0, 0.0, 0.01}, 0.0);
  RelaxationOptions o;
  o.chain_yaw_sigma_rad = 0.001;
  const RelaxationResult stiff = relax_chain(c.chain, c.gps, c.var, o);
  const RelaxationResult free = relax_chain(c.chain, c.gps, c.var, pure());
  EXPECT_TRUE(stiff.converged);
  EXPECT_NEAR(free.correction.yaw, 0.01, 1e-9);
  EXPECT_LT(std::abs(stiff.correction.yaw), 0.01);
  EXPECT_GT(stiff.final_energy, free.final_energy);
}

TEST(RelaxationTest, RejectsMismatchedOrBadInput) {
  const std::vector<Pose2> chain{{0, 0, 0}, {1, 0, 0}};
  const std::vector<Vec2> gps{{0, 0}};
  EXPECT_THROW((void)relax_chain(chain, gps, std::vector<double>{1.0}), OptionsError);
  const std::vector<Vec2> gps2{{0, 0}, {1, 0}};
  EXPECT_THROW((void)relax_chain(chain, gps2, std::vector<double>{1.0, 0.0}), OptionsError);
  EXPECT_THROW((void)relax_chain(chain, gps2, std::vector<double>{1.0, std::nan("")}), OptionsError);
  EXPECT_THROW((void)relax_chain({}, {}, {}), OptionsError);
}

}  // namespace
}  // namespace perennial::mapping
