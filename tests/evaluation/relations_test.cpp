#include "perennial/evaluation/relations.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <sstream>

#include "perennial/core/error.hpp"
#include "perennial/evaluation/xyt_poses.hpp"

namespace perennial::evaluation {
namespace {

// Reference relations from a true path; the estimate is that path seen from another origin (the metric
// must not care) with one pose pushed 0.1 m sideways in its own frame.
TEST(EvalRelations, HandMadeTrajectory) {
  const std::vector<filter::TimedPose> truth{
      {0.0, {0, 0, 0}}, {1.0, {1, 0, 0.5}}, {2.0, {2, 1, 1.0}}, {3.0, {2, 2, 2.0}}};
  std::vector<Relation> relations;
  for (std::size_t i = 0; i + 1 < truth.size(); ++i)
    relations.push_back(
        {truth[i].stamp, truth[i + 1].stamp, truth[i].pose.inverse().compose(truth[i + 1].pose)});
  relations.push_back({0.0, 3.0, truth[0].pose.inverse().compose(truth[3].pose)});
  relations.push_back({3.0, 7.0, Pose2{}});  // beyond the estimate: unusable

  const Pose2 offset{10.0, -5.0, 1.2};
  std::vector<filter::TimedPose> estimate;
  for (const auto& p : truth) estimate.push_back({p.stamp + 2e-4, offset.compose(p.pose)});  // within 1 ms
  estimate[2].pose = estimate[2].pose.compose(Pose2{0.0, 0.1, 0.0});
  const RelationEvaluation r = evaluate_relations(filter::Trajectory(estimate), relations);
  EXPECT_EQ(r.used, 4u);
  EXPECT_EQ(r.unusable, 1u);
  EXPECT_EQ(r.interpolated_poses, 0u);
  ASSERT_EQ(r.errors.size(), 4u);
  EXPECT_NEAR(r.errors[0].translation_m, 0.0, 1e-9);
  EXPECT_NEAR(r.errors[1].translation_m, 0.1, 1e-9);  // 1 -> 2: the end moved 0.1 m
  EXPECT_NEAR(r.errors[2].translation_m, 0.1, 1e-9);  // 2 -> 3: the start moved 0.1 m in its own frame
  EXPECT_NEAR(r.errors[3].translation_m, 0.0, 1e-9);
  EXPECT_NEAR(r.translation_m.mean, 0.05, 1e-9);
  EXPECT_NEAR(r.translation_m.std, 0.05, 1e-9);
  EXPECT_NEAR(r.rotation_deg.mean, 0.0, 1e-9);
}

TEST(EvalRelations, InterpolatesOnlyAcrossShortSpans) {
  const filter::Trajectory estimate(
      std::vector<filter::TimedPose>{{0.0, {0, 0, 0}}, {0.4, {0.4, 0, 0.2}}, {5.0, {5, 0, 0.2}}});
  const std::vector<Relation> relations{{0.0, 0.2, Pose2{0.2, 0.0, 0.1}}, {0.0, 2.0, Pose2{2.0, 0.0, 0.2}}};
  const RelationEvaluation r = evaluate_relations(estimate, relations);
  EXPECT_EQ(r.used, 1u);
  EXPECT_EQ(r.unusable, 1u);  // 2.0 lies in a 4.6 s span
  EXPECT_EQ(r.interpolated_poses, 1u);
  EXPECT_NEAR(r.errors[0].translation_m, 0.0, 1e-9);
  EXPECT_NEAR(r.errors[0].rotation_deg, 0.0, 1e-9);
  RelationOptions exact_only;
  exact_only.interpolate = false;
  EXPECT_EQ(evaluate_relations(estimate, relations, exact_only).used, 0u);
}

TEST(EvalRelations, ReaderIsStrict) {
  std::istringstream ok("1 2 0.5 0.1 0 0 0 -0.2\n");
  const auto r = read_relations(ok, "x.relations");
  ASSERT_EQ(r.size(), 1u);
  EXPECT_NEAR(r[0].motion.yaw, -0.2, 1e-12);
  std::istringstream bad("1 2 0.5 0.1 0 0 0 -0.2\n1 2 0.5\n");
  EXPECT_THROW((void)read_relations(bad, "x.relations"), InputError);
}

// Real data: the Intel Research Lab relations and the GMapping-corrected poses of the benchmark. The data
// README states GMapping scores 0.036 m on the relations its poses cover (both ends at a pose's stamp).
TEST(EvalRelations, IntelGmappingPosesScoreTheKnownFigure) {
  const std::filesystem::path dir = std::filesystem::path(PERENNIAL_SHARED_DATA_DIR) / "carmen";
  if (!std::filesystem::exists(dir / "intel.relations") ||
      !std::filesystem::exists(dir / "intel.gmapping_poses_rawts.txt"))
    GTEST_SKIP() << "needs " << dir.string()
                 << "/intel.relations and intel.gmapping_poses_rawts.txt (shared data absent)";
  const auto relations = read_relations_file(dir / "intel.relations");
  const auto built = filter::build_trajectory(read_xyt_poses_file(dir / "intel.gmapping_poses_rawts.txt"));
  ASSERT_EQ(relations.size(), 2984u);
  EXPECT_EQ(built.trajectory.size(), 910u);
  RelationOptions exact;
  exact.interpolate = false;
  const RelationEvaluation r = evaluate_relations(built.trajectory, relations, exact);
  const RelationEvaluation defaults = evaluate_relations(built.trajectory, relations);
  std::printf(
      "[ intel GMapping ] exact: %zu relations, %.4f +- %.4f m, %.3f +- %.3f deg; default options: %zu "
      "relations (%zu interpolated ends), %.4f m\n",
      r.used, r.translation_m.mean, r.translation_m.std, r.rotation_deg.mean, r.rotation_deg.std,
      defaults.used, defaults.interpolated_poses, defaults.translation_m.mean);
  EXPECT_EQ(r.used + r.unusable, relations.size());
  EXPECT_GT(r.used, 50u);
  EXPECT_NEAR(r.translation_m.mean, 0.036, 0.0015);
  EXPECT_LT(r.rotation_deg.mean, 1.0);
}

}  // namespace
}  // namespace perennial::evaluation
