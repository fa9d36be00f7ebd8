// Simulation benchmarks: ray casting throughput on a full day's scene (per index grid size) and the
// time to simulate a whole default day (all sensors, pcap written to a temporary folder).
#include <benchmark/benchmark.h>

#include <chrono>
#include <ctime>
#include <filesystem>

#include "perennial/simulation/simulator.hpp"

namespace sim = perennial::simulation;

namespace {

const sim::World& world() {
  static const sim::World w = sim::default_world();
  return w;
}

/// Day 2 of the default schedule: a full lot (the heaviest scene).
sim::DayPlan full_day() {
  const auto schedule = sim::make_schedule(2, 1);
  return sim::plan_day(world(), schedule[1], 1);
}

void BM_RayCastFullLot(benchmark::State& state) {
  sim::SceneOptions so;
  so.low_cell_m = static_cast<double>(state.range(0)) / 10.0;
  so.high_cell_m = static_cast<double>(state.range(1)) / 10.0;
  const sim::DayPlan plan = full_day();
  const sim::Scene scene = sim::make_day_scene(world(), plan, so);
  sim::SimulationOptions options;
  options.scene = so;
  const sim::DayDrive drive = sim::make_day_drive(world(), 2, options);
  const sim::Vlp16Simulator lidar(scene, options.rig, options.lidar);
  std::mt19937_64 rng(7);
  std::uint64_t rays = 0;
  double t = 5.0;
  for (auto _ : state) {
    // 0.1 s of sweep (one revolution) per iteration, moving along the drive.
    const auto stats =
        lidar.run(drive.trajectory, nullptr, 0.0, t, t + 0.1, 0.0, rng,
                  [](double, double, const std::array<float, 16>& r, const std::array<std::uint8_t, 16>&) {
                    benchmark::DoNotOptimize(r.data());
                  });
    rays += stats.rays;
    t += 0.5;
    if (t > drive.trajectory.duration() - 1.0) t = 5.0;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RayCastFullLot)
    ->Args({10, 40})
    ->Args({20, 40})
    ->Args({10, 80})
    ->Args({20, 80})
    ->Unit(benchmark::kMillisecond);

void BM_SimulateDefaultDay(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "perennial_simulation_bench";
  const auto schedule = sim::make_schedule(2, 1);
  const sim::DayPlan plan = sim::plan_day(world(), schedule[static_cast<std::size_t>(state.range(0)) - 1], 1);
  sim::SimulationOptions options;
  double wall = 0.0, cpu = 0.0;
  std::uint64_t rays = 0;
  for (auto _ : state) {
    const std::clock_t c0 = std::clock();
    const sim::DayReport r = sim::simulate_day(world(), plan, options, dir / "day");
    cpu += static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
    wall += r.wall_seconds;
    rays += r.lidar.rays;
  }
  std::filesystem::remove_all(dir);
  const auto n = static_cast<double>(state.iterations());
  state.counters["cpu_s_per_day"] = cpu / n;    // one core: the simulation of a day is single-threaded
  state.counters["wall_s_per_day"] = wall / n;  // includes writing ~140 MB of pcap (and a shared machine)
  state.counters["rays_per_cpu_s"] = static_cast<double>(rays) / cpu;
}
BENCHMARK(BM_SimulateDefaultDay)->Arg(1)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
