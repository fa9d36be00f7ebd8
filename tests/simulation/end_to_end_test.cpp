#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../map/test_map_dir.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/simulation/simulator.hpp"
#include "perennial/simulation/world_io.hpp"

namespace perennial::simulation {
namespace {

TEST(SimEndToEnd, TwoShortDaysWriteACompleteCampaign) {
  testing::TempDir tmp("sim_e2e");
  const auto out = tmp.path / "sim";
  std::filesystem::remove_all(out);
  SimulationOptions options;
  options.days = 2;
  options.seed = 9;
  options.max_route_length_m = 40.0;
  int progress = 0;
  options.on_day_done = [&](const DayReport&, int done, int total) {
    EXPECT_LE(done, total);
    ++progress;
  };
  const World world = default_world();
  const auto reports = simulate_campaign(world, options, out);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(progress, 2);
  EXPECT_TRUE(std::filesystem::exists(out / "manifest.yaml"));
  EXPECT_TRUE(std::filesystem::exists(out / "world" / "world.yaml"));
  EXPECT_TRUE(std::filesystem::exists(out / "world" / "fixed_structures.geojson"));
  EXPECT_NO_THROW((void)read_world_yaml(out / "world" / "world.yaml"));
  for (const DayReport& r : reports) {
    const auto dir = out / r.folder;
    const sensor::DayDataset ds = sensor::load_day_dataset(dir);
    EXPECT_EQ(ds.day, r.day);
    EXPECT_TRUE(ds.simulated);
    EXPECT_GT(std::filesystem::file_size(ds.files.lidar_pcap), 100000u);
    EXPECT_GT(r.packets, 100u);
    EXPECT_GT(r.lidar.returns, r.lidar.rays / 3);
    const sensor::DayRecordings rec = sensor::load_day_recordings(ds);
    EXPECT_GT(rec.wheel_speeds.size(), 100u);
    EXPECT_GT(rec.imu.size(), rec.wheel_speeds.size());
    EXPECT_GT(rec.gps.size(), 5u);
    EXPECT_EQ(rec.true_pose.size(), rec.wheel_speeds.size());
    EXPECT_NEAR(rec.true_pose.front().stamp, ds.start_time_unix_s, 1e-6);
    EXPECT_NEAR(r.distance_m, 40.0, 0.5);
  }
  const YAML::Node m = YAML::LoadFile((out / "manifest.yaml").string());
  EXPECT_EQ(m["seed"].as<int>(), 9);
  ASSERT_EQ(m["day_list"].size(), 2u);
  EXPECT_EQ(m["day_list"][1]["folder"].as<std::string>(), "day-02");
  EXPECT_GT(m["day_list"][1]["parked_vehicles"].as<int>(), m["day_list"][0]["parked_vehicles"].as<int>());
  // Same seed, same recordings.
  const auto again = out / "again";
  SimulationOptions one = options;
  one.days = 1;
  (void)simulate_campaign(world, one, again);
  const auto a = sensor::read_imu_csv(out / "day-01" / "imu.csv"),
             b = sensor::read_imu_csv(again / "day-01" / "imu.csv");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_DOUBLE_EQ(a[100].gyro_z, b[100].gyro_z);
  EXPECT_EQ(std::filesystem::file_size(out / "day-01" / "lidar.pcap"),
            std::filesystem::file_size(again / "day-01" / "lidar.pcap"));
  std::filesystem::remove_all(out);
}

TEST(SimEndToEnd, CommandLineSimulatesADay) {
  testing::TempDir tmp("sim_cli");
  const auto out = tmp.path / "sim";
  std::filesystem::remove_all(out);
  const std::string cmd = std::string(PERENNIAL_CLI_PATH) + " simulate --out " + out.string() +
                          " --days 1 --seed 3 --route-length 20 --threads 1 > " + (out.string() + ".log") +
                          " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  EXPECT_TRUE(std::filesystem::exists(out / "day-01" / "dataset.yaml"));
  EXPECT_GT(std::filesystem::file_size(out / "day-01" / "lidar.pcap"), 0u);
  std::ifstream log(out.string() + ".log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("day 1/1"), std::string::npos) << text;
  // The written world is a valid --world input (a user starts from it).
  const auto again = out.string() + "-world";
  const std::string from_world = std::string(PERENNIAL_CLI_PATH) + " simulate --out " + again + " --world " +
                                 (out / "world" / "world.yaml").string() +
                                 " --days 1 --route-length 10 --no-lidar --threads 1 > /dev/null 2>&1";
  EXPECT_EQ(std::system(from_world.c_str()), 0) << from_world;
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(again) / "day-01" / "gps.csv"));
  std::filesystem::remove_all(again);
  const std::string bad =
      std::string(PERENNIAL_CLI_PATH) + " simulate --out " + out.string() + " --days 0 > /dev/null 2>&1";
  EXPECT_NE(std::system(bad.c_str()), 0);
  std::filesystem::remove_all(out);
  std::filesystem::remove(out.string() + ".log");
}

}  // namespace
}  // namespace perennial::simulation
