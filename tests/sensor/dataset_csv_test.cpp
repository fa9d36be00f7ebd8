#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "perennial/core/error.hpp"
#include "perennial/sensor/dataset/csv_io.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"

namespace perennial::sensor {
namespace {

/// A CSV's text: its header line and rows (appended, not `std::string(h) + "..."`, on which GCC 12 at -O1
/// warns -Warray-bounds falsely).
std::string with_rows(const char* header, const char* rows) {
  std::string text = header;
  text += rows;
  return text;
}

class DatasetCsv : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("perennial_dataset_csv_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  /// Expects an InputError whose message contains `needle`.
  template <typename F>
  static void expect_error(F&& f, const std::string& needle) {
    try {
      f();
      ADD_FAILURE() << "no exception, expected one containing '" << needle << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
  std::filesystem::path dir_;
};

TEST_F(DatasetCsv, WheelSpeedsRoundTrip) {
  const std::vector<WheelSpeeds> rows = {{1617685545.0, 1.0, 1.01, 0.99, 1.02},
                                         {1617685545.02, -0.5, 0.0, 3.25, 4.5}};
  const auto p = dir_ / "w.csv";
  write_wheel_speeds_csv(p, rows);
  const auto back = read_wheel_speeds_csv(p);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_NEAR(back[i].stamp, rows[i].stamp, 1e-6);
    EXPECT_NEAR(back[i].front_left, rows[i].front_left, 1e-5);
    EXPECT_NEAR(back[i].front_right, rows[i].front_right, 1e-5);
    EXPECT_NEAR(back[i].rear_left, rows[i].rear_left, 1e-5);
    EXPECT_NEAR(back[i].rear_right, rows[i].rear_right, 1e-5);
  }
}

TEST_F(DatasetCsv, ImuGpsAndTruePoseRoundTrip) {
  const auto pi = dir_ / "imu.csv", pg = dir_ / "gps.csv", pt = dir_ / "pose.csv";
  write_imu_csv(pi, {{10.0, 0.001, -0.002, 0.3}, {10.005, 0.0, 0.0, -0.25}});
  write_gps_csv(pg, {{10.0, 47.2488, -1.55, 41.6, 0.015, 0.016, 0.03, GpsFix::Quality::kRtkFixed},
                     {11.0, 47.24881, -1.55001, 41.7, 0.15, 0.15, 0.3, GpsFix::Quality::kRtkFloat}});
  write_true_pose_csv(pt, {{10.0, 1.5, -2.25, 0.0, 0.01, -0.02, 3.0}});
  const auto imu = read_imu_csv(pi);
  ASSERT_EQ(imu.size(), 2u);
  EXPECT_NEAR(imu[1].gyro_z, -0.25, 1e-8);
  const auto gps = read_gps_csv(pg);
  ASSERT_EQ(gps.size(), 2u);
  EXPECT_NEAR(gps[0].latitude_deg, 47.2488, 1e-10);
  EXPECT_NEAR(gps[1].longitude_deg, -1.55001, 1e-10);
  EXPECT_EQ(gps[0].quality, GpsFix::Quality::kRtkFixed);
  EXPECT_EQ(gps[1].quality, GpsFix::Quality::kRtkFloat);
  EXPECT_NEAR(gps[1].sigma_up_m, 0.3, 1e-4);
  const auto pose = read_true_pose_csv(pt);
  ASSERT_EQ(pose.size(), 1u);
  EXPECT_NEAR(pose[0].y, -2.25, 1e-5);
  EXPECT_NEAR(pose[0].yaw, 3.0, 1e-7);
}

TEST_F(DatasetCsv, BadRowNamesFileAndLine) {
  const auto p = write("w.csv", with_rows(kWheelSpeedsHeader, "\n1.0,1,1,1,1\n1.02,1,1,1,1\n1.04,1,x,1,1\n"));
  expect_error([&] { (void)read_wheel_speeds_csv(p); }, p.string() + ":4:");
}

TEST_F(DatasetCsv, NanIsRejected) {
  const auto p = write("imu.csv", with_rows(kImuHeader, "\n1.0,0,0,0\n1.005,0,nan,0\n"));
  expect_error([&] { (void)read_imu_csv(p); }, ":3: column 3: non-finite");
}

TEST_F(DatasetCsv, BackwardsTimeIsRejected) {
  const auto p = write("pose.csv", with_rows(kTruePoseHeader, "\n2.0,0,0,0,0,0,0\n1.9,0,0,0,0,0,0\n"));
  expect_error([&] { (void)read_true_pose_csv(p); }, ":3: timestamp 1.900000 does not increase");
}

TEST_F(DatasetCsv, BadHeaderColumnsAndQualityAreRejected) {
  const auto h = write("h.csv", "stamp,fl,fr,rl,rr\n1,1,1,1,1\n");
  expect_error([&] { (void)read_wheel_speeds_csv(h); }, ":1: bad header");
  const auto c = write("c.csv", with_rows(kImuHeader, "\n1.0,0,0\n"));
  expect_error([&] { (void)read_imu_csv(c); }, ":2: expected 4 columns, got 3");
  const auto q = write("q.csv", with_rows(kGpsHeader, "\n1.0,47.2,-1.5,40,0.01,0.01,0.02,3\n"));
  expect_error([&] { (void)read_gps_csv(q); }, ":2: quality 3");
  const auto e = write("e.csv", "");
  expect_error([&] { (void)read_gps_csv(e); }, "empty file");
  expect_error([&] { (void)read_gps_csv(dir_ / "missing.csv"); }, "cannot open");
}

TEST_F(DatasetCsv, SkipBadRowsKeepsTheRestAndReportsThem) {
  const auto p = write("w.csv", std::string("# comment\n") + kWheelSpeedsHeader +
                                    "\n1.0,1,1,1,1\n0.5,1,1,1,1\n1.1,1,inf,1,1\n1.2,2,2,2,2\n");
  CsvReadReport report;
  const auto rows = read_wheel_speeds_csv(p, {.skip_bad_rows = true}, &report);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_DOUBLE_EQ(rows[1].stamp, 1.2);
  ASSERT_EQ(report.skipped.size(), 2u);
  EXPECT_NE(report.skipped[0].find(":4:"), std::string::npos) << report.skipped[0];
  EXPECT_NE(report.skipped[1].find(":5:"), std::string::npos) << report.skipped[1];
  EXPECT_EQ(report.rows_read, 2u);
}

TEST_F(DatasetCsv, DayDatasetRoundTrip) {
  DayDataset d;
  d.directory = dir_;
  d.day = 7;
  d.local_time = "2021-04-14T11:00:00+02:00";
  d.start_time_unix_s = 1618390800.25;
  d.end_time_unix_s = 1618390950.5;
  d.simulated = true;
  d.origin = {47.2488, -1.55, 40.0};
  d.T_car_lidar = {0.5, 0.01, 1.85, 0.0035, -0.006, 0.0087};
  d.gps_antenna_car_m = {1.0, 0.0, 1.6};
  d.sensors.gps_sigma_horizontal_m = 0.02;
  d.files = {dir_ / "lidar.pcap", dir_ / "wheel_speeds.csv", dir_ / "imu.csv", dir_ / "gps.csv",
             dir_ / "true_pose.csv"};
  write_wheel_speeds_csv(d.files.wheel_speeds, {{1618390800.25, 0, 0, 0, 0}});
  write_imu_csv(d.files.imu, {{1618390800.25, 0, 0, 0}});
  write_gps_csv(d.files.gps, {});
  write_true_pose_csv(*d.files.true_pose, {{1618390800.25, 0, 0, 0, 0, 0, 0}});
  std::ofstream(d.files.lidar_pcap) << "x";
  write_day_dataset(d);
  const DayDataset b = load_day_dataset(dir_);
  EXPECT_EQ(b.day, 7);
  EXPECT_EQ(b.local_time, d.local_time);
  EXPECT_DOUBLE_EQ(b.start_time_unix_s, d.start_time_unix_s);
  EXPECT_TRUE(b.simulated);
  EXPECT_NEAR(b.origin.latitude_deg, 47.2488, 1e-12);
  EXPECT_NEAR(b.T_car_lidar.z, 1.85, 1e-12);
  EXPECT_NEAR(b.T_car_lidar.yaw, 0.0087, 1e-12);
  EXPECT_NEAR(b.gps_antenna_car_m.x, 1.0, 1e-12);
  EXPECT_NEAR(b.vehicle.track_m, 1.511, 1e-12);
  EXPECT_NEAR(b.vehicle.wheelbase_m, 2.588, 1e-12);
  EXPECT_NEAR(b.sensors.gps_sigma_horizontal_m, 0.02, 1e-12);
  EXPECT_EQ(b.files.imu, dir_ / "imu.csv");
  ASSERT_TRUE(b.files.true_pose.has_value());
  const DayRecordings rec = load_day_recordings(b);
  EXPECT_EQ(rec.wheel_speeds.size(), 1u);
  EXPECT_EQ(rec.true_pose.size(), 1u);
  EXPECT_TRUE(rec.gps.empty());
}

TEST_F(DatasetCsv, DayDatasetMissingKeyOrFileIsNamed) {
  write("dataset.yaml", "format: perennial-day\nversion: 1\nday: 3\n");
  expect_error([&] { (void)load_day_dataset(dir_); }, "missing key 'local_time'");
  expect_error([&] { (void)load_day_dataset(dir_ / "nowhere"); }, "dataset.yaml: cannot open");
}

// Found by fuzzing (fuzz_dataset_yaml): a document or a section that is a scalar or a list made
// yaml-cpp throw YAML::BadSubscript out of the reader.
TEST_F(DatasetCsv, DayDatasetThatIsNotAMapIsNamed) {
  write("dataset.yaml", "rosbag2_");
  expect_error([&] { (void)load_day_dataset(dir_); }, "dataset.yaml:1: 'the document' is not a map of keys");
  write("dataset.yaml", "- format\n- version\n");
  expect_error([&] { (void)load_day_dataset(dir_); }, "'the document' is not a map of keys");
  write("dataset.yaml",
        "format: perennial-day\nversion: 1\nday: 3\nlocal_time: x\nstart_time_unix_s: 1\n"
        "end_time_unix_s: 2\ngeoreference: [1, 2]\n");
  expect_error([&] { (void)load_day_dataset(dir_); }, "dataset.yaml:7: 'georeference' is not a map of keys");
}

}  // namespace
}  // namespace perennial::sensor
