#include "perennial/evaluation/tum.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <numbers>
#include <sstream>
#include <string>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"

namespace perennial::evaluation {
namespace {

TEST(Tum, RoundTripThroughAFile) {
  std::vector<filter::TimedPose> poses;
  for (int i = 0; i < 100; ++i)
    poses.push_back(
        {1673400472.123456789 + 0.02 * i, {0.5 * i - 3.0, -0.25 * i, normalize_angle(0.1 * i - 3.0)}});
  testing::TempDir tmp("perennial_tum");
  const auto path = tmp.path / "round_trip.txt";
  write_tum_file(path, poses);
  const auto back = read_tum_file(path);
  std::filesystem::remove(path);
  ASSERT_EQ(back.size(), poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(back[i].stamp, poses[i].stamp, 1e-6);
    EXPECT_NEAR(back[i].pose.x, poses[i].pose.x, 1e-6);
    EXPECT_NEAR(back[i].pose.y, poses[i].pose.y, 1e-6);
    EXPECT_NEAR(normalize_angle(back[i].pose.yaw - poses[i].pose.yaw), 0.0, 1e-8);
  }
}

TEST(Tum, WritesYawAsAQuaternionAboutZ) {
  std::ostringstream out;
  const filter::TimedPose p{1.5, {1.0, 2.0, std::numbers::pi / 2}};
  write_tum(out, std::span(&p, 1));
  EXPECT_EQ(out.str(), "1.500000000 1.000000 2.000000 0 0 0 0.707106781 0.707106781\n");
}

TEST(Tum, ReaderSkipsCommentsAndNamesTheBadLine) {
  std::istringstream ok("# t x y z qx qy qz qw\n\n0 1 2 0 0 0 0 1\n");
  EXPECT_EQ(read_tum(ok, "ok.txt").size(), 1u);
  auto expect_error = [](const std::string& text, const std::string& what) {
    std::istringstream in(text);
    try {
      (void)read_tum(in, "traj.txt");
      FAIL() << "expected InputError for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("0 1 2 0 0 0 0 1\n# c\n1 1 2 0 0 0 x 1\n", "traj.txt:3:");
  expect_error("0 1 2 0 0 0 0 1\n1 1 2 0 0 0 1\n", "traj.txt:2: expected 8 values, found 7");
  expect_error("0 1 2 0 0 0 0 2\n", "quaternion norm");
  expect_error("0 1 2 0 0 0 0 1 5\n", "found 9");
  expect_error("0 1 2 0 0 0 0 1abc\n", "not a number");
  expect_error("0 nan 2 0 0 0 0 1\n", "traj.txt:1:");
}

}  // namespace
}  // namespace perennial::evaluation
