#pragma once
// Test setup shared by the drive-level tests: a short simulated campaign and a map of its day 1 built by
// `build-map --poses` at the simulator's true poses (optionally with the fixed-structure mask), all through
// the CLI like a user would make them.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "perennial/evaluation/tum.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "run_cli.hpp"

namespace perennial::testing {

/// Writes root/sim (the campaign), root/truth.tum (day 1's true poses) and root/map (day 1 at those poses).
inline void simulate_with_truth_map(const std::filesystem::path& root, int days, int route_length_m,
                                    bool with_mask) {
  const std::filesystem::path sim = root / "sim", map = root / "map", truth = root / "truth.tum";
  auto r = run_cli("simulate --out " + sim.string() + " --days " + std::to_string(days) + " --route-length " +
                   std::to_string(route_length_m) + " --threads 2");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto day = sensor::load_day_dataset(sim / "day-01");
  std::vector<filter::TimedPose> poses;
  for (const auto& p : sensor::read_true_pose_csv(*day.files.true_pose))
    poses.push_back({p.stamp, Pose2{p.x, p.y, p.yaw}});
  evaluation::write_tum_file(truth, poses);
  r = run_cli("build-map --dataset " + (sim / "day-01").string() + " --poses " + truth.string() + " --out " +
              map.string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  if (!with_mask) return;
  r = run_cli("mask from-geojson " + map.string() + " " +
              (sim / "world" / "fixed_structures.geojson").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace perennial::testing
