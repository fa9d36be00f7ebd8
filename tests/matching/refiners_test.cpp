// The two refinements below the lattice, tested directly: the sub-cell Gauss-Newton of eq. 1's map
// (refine_subcell) and the point-to-line ICP of map building (ReferenceFrame::refine). Each must recover a
// known offset smaller than a cell, stay within its reach, and say through its covariance which direction
// the scene does not constrain (a corridor: along its walls).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "../map/test_map_dir.hpp"
#include "perennial/map/map_frame.hpp"
#include "perennial/matching/scan_to_scan.hpp"
#include "perennial/matching/subcell_refiner.hpp"
#include "synthetic_scene.hpp"

namespace perennial::matching {
namespace {

/// A corridor 6 m wide along x, open far beyond a scan's range: nothing fixes the position along it.
testing::Scene corridor() {
  testing::Scene s;
  s.walls.push_back({{-200, 3}, {200, 3}});
  s.walls.push_back({{-200, -3}, {200, -3}});
  return s;
}

struct MapOf {
  testing::TempDir dir{"refiners"};
  map::TileStore store = map::TileStore::create(dir.path, map::MapMetadata{});
  map::TileCache cache{store, {}};
  explicit MapOf(const testing::Scene& scene) {
    std::mt19937_64 rng(23);
    for (double x = -20; x <= 20; x += 1.0)
      for (const Pose2 T : {Pose2{x, 0.2, 0.0}, Pose2{x, -0.2, M_PI}})
        map::apply_map_frame(
            cache, map::build_map_frame(cache.grid(), scene.scan(T, 1800, 0.01, rng), T, {0.0, 0}), {});
  }
  map::SubMap around(Vec2 c) {
    cache.require_disc(c, 40.0);
    return map::SubMap::assemble(cache, c, 40.0);
  }
};

double position_error(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(SubcellRefiner, RecoversAnOffsetBelowTheCellSizeFromTheLatticePose) {
  MapOf m(testing::Scene::parking());
  std::mt19937_64 rng(29);
  const Pose2 truth{2.37, 0.14, 0.012};
  const OccupancyVector scan = testing::Scene::parking().scan(truth, 1800, 0.01, rng);
  const map::SubMap sub = m.around({truth.x, truth.y});
  // The nearest cell corner and a heading half a yaw step off: where the lattice leaves the refiner.
  const Pose2 start{std::round(truth.x * 10) / 10, std::round(truth.y * 10) / 10, truth.yaw + 0.0012};
  ASSERT_GT(position_error(start, truth), 0.03);
  const SubcellRefinement r = refine_subcell(sub, scan.points, start, 0.0, {});
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 0);
  // A wall's cell holds it somewhere inside: up to half a cell of map bias (measured here: 6 mm).
  EXPECT_LT(position_error(r.pose, truth), 0.02);
  EXPECT_LT(position_error(r.pose, truth), position_error(start, truth) / 2);
  EXPECT_LT(std::abs(normalize_angle(r.pose.yaw - truth.yaw)), 0.001);
  EXPECT_GT(r.covariance.determinant(), 0.0);
}

TEST(SubcellRefiner, NeverLeavesItsReachAndSaysACorridorIsWeakAlongIt) {
  MapOf m(corridor());
  std::mt19937_64 rng(31);
  const Pose2 truth{0.33, 0.27, 0.0};
  const OccupancyVector scan = corridor().scan(truth, 1800, 0.01, rng);
  const map::SubMap sub = m.around({0.0, 0.0});
  SubcellRefinerOptions o;
  o.max_shift_cells = 1.0;
  // 0.6 m off across the corridor: the map's gradient pulls the pose, but the reach stops it at one cell.
  const Pose2 start{0.3, 0.87, 0.0};
  const SubcellRefinement r = refine_subcell(sub, scan.points, start, 0.0, o);
  EXPECT_LE(position_error(r.pose, start), 0.1 + 1e-9) << "left the reach of one cell";
  // From a start within the walls' interpolation (bilinear: one cell), they bring it home across.
  const SubcellRefinement near = refine_subcell(sub, scan.points, {0.3, 0.30, 0.0}, 0.0, o);
  EXPECT_TRUE(near.converged);
  EXPECT_LT(std::abs(near.pose.y - truth.y), 0.02);
  EXPECT_GT(near.covariance(0, 0), 25.0 * near.covariance(1, 1)) << "along the walls must be the weak axis";
}

TEST(PointToLineIcp, FollowsThePriorAlongACorridorAndTheWallsAcrossIt) {
  const testing::Scene scene = corridor();
  std::mt19937_64 rng(37);
  ScanToScanOptions o;
  const Pose2 previous{0.0, 0.1, 0.0}, current{0.40, 0.16, 0.01};
  const ReferenceFrame frame = ReferenceFrame::build(scene.scan(previous, 1800, 0.005, rng), o);
  const std::vector<Point2f> points =
      thin_points(scene.scan(current, 1800, 0.005, rng).points, o.resolution_m, o.max_range_m, o.max_points);
  const Pose2 truth = previous.inverse().compose(current);
  // The odometry says 0.45 m along (5 cm too far) and 3 cm off across; the prior is the odometry.
  const Pose2 odometry{truth.x + 0.05, truth.y - 0.03, truth.yaw};
  const auto refine = [&](double sigma_xy) {
    Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
    info.diagonal() << 1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_xy * sigma_xy), 1.0 / (0.01 * 0.01);
    return frame.refine(points, odometry, o, odometry, info);
  };
  const ReferenceFrame::Refinement tight = refine(0.01), loose = refine(1.0);
  ASSERT_TRUE(tight.ok);
  ASSERT_TRUE(loose.ok);
  EXPECT_GT(tight.pairs, 500u);
  EXPECT_LT(tight.rms_m, 0.02);
  // Across, the walls win over either prior.
  EXPECT_LT(std::abs(tight.pose.y - truth.y), 0.005);
  EXPECT_LT(std::abs(loose.pose.y - truth.y), 0.005);
  EXPECT_LT(std::abs(normalize_angle(tight.pose.yaw - truth.yaw)), 0.002);
  // Along, the walls say nothing: a tight prior keeps the odometry's 0.45 m, and the covariance says the
  // along-track position is the weak one.
  EXPECT_NEAR(tight.pose.x, odometry.x, 0.005);
  EXPECT_GT(tight.covariance(0, 0), 4.0 * tight.covariance(1, 1));
  EXPECT_GT(loose.covariance(0, 0), 100.0 * loose.covariance(1, 1));
}

}  // namespace
}  // namespace perennial::matching
