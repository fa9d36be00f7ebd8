// Filter stage costs: one EKF prediction (50 Hz), one pose / GPS update, and odometry integration of one
// minute of data (3000 wheel samples + 12000 gyro samples).
#include <benchmark/benchmark.h>

#include <vector>

#include "perennial/filter/odometry.hpp"
#include "perennial/filter/pose_filter.hpp"

namespace {

using namespace perennial;

void BM_PosePredict(benchmark::State& state) {
  filter::PoseFilter f;
  f.initialize(Pose2{}, Eigen::Matrix3d::Identity() * 0.01);
  for (auto _ : state) {
    f.predict(0.1, 0.002, 0.02);
    benchmark::DoNotOptimize(f.state());
  }
}
BENCHMARK(BM_PosePredict);

void BM_PoseUpdate(benchmark::State& state) {
  filter::PoseFilter f;
  f.initialize(Pose2{}, Eigen::Matrix3d::Identity() * 0.01);
  const Eigen::Matrix3d R = Eigen::Matrix3d::Identity() * 0.0025;
  for (auto _ : state) {
    f.predict(0.1, 0.0, 0.02);
    benchmark::DoNotOptimize(f.update_pose(f.pose(), R));
  }
}
BENCHMARK(BM_PoseUpdate);

void BM_GpsUpdate(benchmark::State& state) {
  filter::PoseFilter f;
  f.initialize(Pose2{}, Eigen::Matrix3d::Identity() * 0.01);
  const Eigen::Matrix2d R = Eigen::Matrix2d::Identity() * 4e-4;
  for (auto _ : state) {
    f.predict(0.1, 0.0, 0.02);
    benchmark::DoNotOptimize(f.update_position({f.pose().x + 1.0, f.pose().y}, R, {1.0, 0.0}));
  }
}
BENCHMARK(BM_GpsUpdate);

void BM_OdometryOneMinute(benchmark::State& state) {
  std::vector<sensor::WheelSpeeds> wheels;
  std::vector<sensor::ImuSample> imu;
  for (int i = 0; i < 3000; ++i) wheels.push_back({i * 0.02, 5.0, 5.0, 4.8, 5.2});
  for (int i = 0; i < 12000; ++i) imu.push_back({i * 0.005, 0.0, 0.0, 0.1});
  for (auto _ : state) benchmark::DoNotOptimize(filter::integrate_odometry(wheels, imu));
  state.SetItemsProcessed(state.iterations() * 3000);
}
BENCHMARK(BM_OdometryOneMinute);

}  // namespace
