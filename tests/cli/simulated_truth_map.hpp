#pragma once
// Test setup shared by the drive-level tests: a short simulated campaign and a map of its day 1 built by
// `build-map --poses` at the simulator's true poses (optionally with the fixed-structure mask), all through
// the CLI like a user would make them.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "perennial/evaluation/tum.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "run_cli.hpp"

namespace perennial::testing {

/// Simulates the campaign and builds its truth map into `root` (root/sim, root/truth.tum, root/map).
inline void make_truth_campaign(const std::filesystem::path& root, int days, int route_length_m) {
  const std::filesystem::path sim = root / "sim", map = root / "map", truth = root / "truth.tum";
  auto r = run_cli("simulate --out " + sim.string() + " --days " + std::to_string(days) + " --route-length " +
                   std::to_string(route_length_m) + " --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto day = sensor::load_day_dataset(sim / "day-01");
  std::vector<filter::TimedPose> poses;
  for (const auto& p : sensor::read_true_pose_csv(*day.files.true_pose))
    poses.push_back({p.stamp, Pose2{p.x, p.y, p.yaw}});
  evaluation::write_tum_file(truth, poses);
  r = run_cli("build-map --dataset " + (sim / "day-01").string() + " --poses " + truth.string() + " --out " +
              map.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

/// The campaign of (days, route length) made once per build of the CLI and shared by the test processes
/// that ask for it (each test runs in a process of its own): a folder under the temporary directory, made
/// under a lock by the first one, keyed by the CLI binary (path, size, time), so a rebuilt simulator makes
/// a new one (and the stale ones of the same binary path are removed).
inline std::filesystem::path shared_truth_campaign(int days, int route_length_m) {
  namespace fs = std::filesystem;
  const fs::path cli(PERENNIAL_CLI_PATH);
  const std::string prefix =
      fmt::format("d{}_r{}_{}_", days, route_length_m, std::hash<std::string>{}(fs::absolute(cli).string()));
  const std::string key =
      fmt::format("{}{}_{}", prefix, fs::file_size(cli), fs::last_write_time(cli).time_since_epoch().count());
  const fs::path cache = fs::temp_directory_path() / "perennial_test_campaigns";
  fs::create_directories(cache);
  const fs::path entry = cache / key;
  const int fd = ::open((cache / (prefix + ".lock")).c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  EXPECT_GE(fd, 0) << "cannot open the lock of " << cache;
  if (fd >= 0) ::flock(fd, LOCK_EX);
  if (!fs::exists(entry / "complete")) {
    for (const auto& e : fs::directory_iterator(cache))  // older builds' campaigns of these parameters
      if (e.is_directory() && e.path().filename().string().rfind(prefix, 0) == 0) fs::remove_all(e.path());
    const fs::path partial = cache / (key + ".partial");
    fs::remove_all(partial);
    fs::create_directories(partial);
    make_truth_campaign(partial, days, route_length_m);
    if (!::testing::Test::HasFatalFailure()) {  // a failed making is not shared
      std::ofstream(partial / "complete") << "made by " << cli.string() << "\n";
      fs::rename(partial, entry);
    }
  }
  if (fd >= 0) ::close(fd);  // releases the lock
  EXPECT_TRUE(fs::exists(entry / "complete")) << entry;
  return entry;
}

/// Writes root/sim (the campaign), root/truth.tum (day 1's true poses) and root/map (day 1 at those poses),
/// copied from the shared campaign of these parameters; with_mask rasterises the world's fixed structures
/// onto root/map.
inline void simulate_with_truth_map(const std::filesystem::path& root, int days, int route_length_m,
                                    bool with_mask) {
  namespace fs = std::filesystem;
  const fs::path shared = shared_truth_campaign(days, route_length_m);
  fs::create_directories(root);
  for (const char* name : {"sim", "map", "truth.tum"})
    fs::copy(shared / name, root / name, fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  if (!with_mask) return;
  const auto r = run_cli("mask from-geojson " + (root / "map").string() + " " +
                         (root / "sim" / "world" / "fixed_structures.geojson").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

}  // namespace perennial::testing
