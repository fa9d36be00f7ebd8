// Time per scan of map-based localization on the Freiburg CARMEN logs (intel, aces, fr079): the map is
// built once from the GMapping reference poses (0.05 m cells, as the peer measurement), then every
// scan of the log is localized from raw odometry, starting at the first reference pose. One benchmark
// iteration is the whole log (reading excluded); the counters give milliseconds per scan and the real-time
// factor on one core. The Localizer with either matcher: `index` (eq. 1, the default of the day folders)
// and `likelihood` (the likelihood field, the CLI's default for CARMEN logs).
//
//   build/<dir>/bench/carmen_bench [--carmen_dir=DIR] [--benchmark_filter=intel]
// DIR defaults to ../shared/data/carmen next to the project (a log that is absent is skipped with a message).
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "perennial/localization/carmen_inputs.hpp"
#include "perennial/localization/localizer.hpp"
#include "perennial/map/tile_store.hpp"
#include "perennial/mapping/build_map.hpp"

namespace {

namespace lz = perennial::localization;
namespace mp = perennial::mapping;

std::filesystem::path g_carmen_dir =
    std::filesystem::path(__FILE__).parent_path() / "../../shared/data/carmen";

struct Prepared {
  lz::CarmenInputs inputs;
  std::filesystem::path map_dir;
  perennial::filter::TimedPose start;  // drive clock
  lz::LocalizerOptions options;
};

/// Reads the log and builds its map once per process (in a temporary folder, removed at exit).
const Prepared* prepare(const std::string& name, std::string& why) {
  static std::map<std::string, std::unique_ptr<Prepared>> cache;
  if (const auto it = cache.find(name); it != cache.end()) return it->second.get();
  const std::filesystem::path log = g_carmen_dir / (name + ".clf.bz2");
  const std::filesystem::path poses = g_carmen_dir / (name + ".gmapping_poses_rawts.txt");
  if (!std::filesystem::exists(log) || !std::filesystem::exists(poses)) {
    why = fmt::format("needs {} and {}", log.string(), poses.string());
    return nullptr;
  }
  auto p = std::make_unique<Prepared>();
  p->map_dir =
      std::filesystem::temp_directory_path() / fmt::format("perennial_carmen_bench_{}_{}", name, ::getpid());
  std::filesystem::remove_all(p->map_dir);
  mp::BuildMapOptions bo;
  bo.grid.resolution_m = 0.05;
  bo.poses = poses;
  (void)mp::build_map_from_carmen(log, p->map_dir, bo);
  p->options = lz::carmen_localizer_options();
  p->inputs = lz::load_carmen_inputs(log, p->options);  // with the ODOM velocities (reversing fix)
  const perennial::filter::Trajectory ref = mp::read_pose_file(poses);
  p->start = {lz::drive_time_of(p->inputs, ref[0].stamp), ref[0].pose};
  return cache.emplace(name, std::move(p)).first->second.get();
}

void BM_CarmenLocalize(benchmark::State& state, const std::string& name, bool likelihood) {
  std::string why;
  const Prepared* p = prepare(name, why);
  if (p == nullptr) {
    state.SkipWithError(why.c_str());
    return;
  }
  perennial::map::TileStore store = perennial::map::TileStore::open(p->map_dir);
  std::size_t scans = 0, accepted = 0;
  double drive_s = 0.0, busy_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    perennial::map::TileCacheOptions co = p->options.cache;
    co.write_back = false;
    perennial::map::TileCache cache(store, co);
    lz::LocalizerOptions lo = p->options;
    if (likelihood) {
      lo.matcher_kind = perennial::matching::MatcherKind::kLikelihoodField;
      lo = lz::carmen_localizer_options(lo);
    }
    lz::Localizer loc(cache, lo, p->start.pose, p->start.stamp);
    double previous = p->start.stamp;
    const auto& day = p->inputs.day;
    for (const auto& scan : day.scans) {
      if (scan.stamp < p->start.stamp) continue;
      loc.predict(perennial::filter::increment_between(day.odometry, previous, scan.stamp));
      previous = scan.stamp;
      benchmark::DoNotOptimize(loc.process(scan));
    }
    scans = loc.counters().scans;
    accepted = loc.counters().accepted;
    drive_s = previous - p->start.stamp;
    busy_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  const double per_iteration = busy_s / static_cast<double>(state.iterations());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * scans));
  state.counters["scans"] = static_cast<double>(scans);
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["ms_per_scan"] = 1e3 * per_iteration / static_cast<double>(std::max<std::size_t>(scans, 1));
  state.counters["real_time_x"] = per_iteration > 0 ? drive_s / per_iteration : 0.0;
}

BENCHMARK_CAPTURE(BM_CarmenLocalize, intel_index, std::string("intel"), false)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_CarmenLocalize, aces_index, std::string("aces"), false)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_CarmenLocalize, fr079_index, std::string("fr079"), false)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_CarmenLocalize, intel_likelihood, std::string("intel"), true)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_CarmenLocalize, aces_likelihood, std::string("aces"), true)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK_CAPTURE(BM_CarmenLocalize, fr079_likelihood, std::string("fr079"), true)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);

}  // namespace

int main(int argc, char** argv) {
  // --carmen_dir=DIR is ours; everything else goes to Google Benchmark.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--carmen_dir=", 0) == 0)
      g_carmen_dir = a.substr(13);
    else
      rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (const char* name : {"intel", "aces", "fr079"})
    std::filesystem::remove_all(std::filesystem::temp_directory_path() /
                                fmt::format("perennial_carmen_bench_{}_{}", name, ::getpid()));
  return 0;
}
