// Speed of the map engine: matching-index evaluations (points x poses per second, one core) and the
// map-frame update (rays and cells per second). Sizes are the paper's: a 60 m x 60 m sub-map of 0.10 m
// cells, occupancy vectors of 2 000 to 20 000 points, 100 to 1 000 candidate poses per scan.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "perennial/map/map_frame.hpp"
#include "perennial/matching/matching_index.hpp"

namespace {

using namespace perennial;

/// A parking-lot-like sub-map: free space with rows of occupied car outlines and scattered posts.
map::SubMap parking_sub_map() {
  map::SubMap m(map::TileGrid(), map::CellIndex{-300, -300}, 600, 600);
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> noise(0, 15), coin(0, 40);
  for (int y = 0; y < 600; ++y)
    for (int x = 0; x < 600; ++x) {
      const bool row = (y % 120 > 40 && y % 120 < 60) && (x % 25 < 2 || y % 120 == 41 || y % 120 == 59);
      const bool post = coin(rng) == 0 && (x * 7 + y * 3) % 97 == 0;
      m.set(x, y, static_cast<std::uint8_t>(row || post ? 100 - noise(rng) : noise(rng)), post);
    }
  return m;
}

std::vector<Point2f> scan_points(int n) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<float> r(3.0f, 25.0f), a(-3.14159f, 3.14159f);
  std::vector<Point2f> pts(static_cast<std::size_t>(n));
  for (auto& p : pts) {
    const float rr = r(rng), aa = a(rng);
    p = {rr * std::cos(aa), rr * std::sin(aa)};
  }
  return pts;
}

/// Poses as the localizer draws them: ten yaws, the rest of the poses translations on the cell lattice.
void BM_MatchingIndexFast(benchmark::State& state) {
  const map::SubMap m = parking_sub_map();
  const auto pts = scan_points(static_cast<int>(state.range(0)));
  const int poses = static_cast<int>(state.range(1));
  const double alpha = static_cast<double>(state.range(2));
  matching::MatchingIndexEvaluator eval(m, alpha);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> d(0.0, 3.0);
  std::vector<std::pair<int, int>> offsets(static_cast<std::size_t>(poses));
  for (auto& o : offsets) o = {static_cast<int>(d(rng)), static_cast<int>(d(rng))};
  const int yaws = 10;
  for (auto _ : state) {
    double best = 0.0;
    for (int k = 0; k < yaws; ++k) {
      eval.set_rotation(pts, 0.01 * k);
      for (int i = k; i < poses; i += yaws)
        best = std::max(best, eval.evaluate(offsets[i].first, offsets[i].second).index);
    }
    benchmark::DoNotOptimize(best);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * poses);
  state.counters["point_poses_per_s"] = benchmark::Counter(static_cast<double>(state.range(0) * poses),
                                                           benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MatchingIndexFast)
    ->ArgNames({"points", "poses", "alpha"})
    ->Args({2000, 100, 0})
    ->Args({2000, 1000, 0})
    ->Args({20000, 100, 0})
    ->Args({20000, 1000, 0})
    ->Args({2000, 1000, 3})
    ->Args({20000, 1000, 3})
    ->Unit(benchmark::kMillisecond);

/// The plain reference: a float transform per point-pose (what the fast path is measured against).
void BM_MatchingIndexReference(benchmark::State& state) {
  const map::SubMap m = parking_sub_map();
  const auto pts = scan_points(static_cast<int>(state.range(0)));
  const int poses = static_cast<int>(state.range(1));
  for (auto _ : state) {
    double best = 0.0;
    for (int i = 0; i < poses; ++i)
      best = std::max(
          best, matching::matching_index_reference(m, pts, Pose2{0.01 * i, -0.02 * i, 0.001 * i}, 0.0).index);
    benchmark::DoNotOptimize(best);
  }
  state.SetItemsProcessed(state.iterations() * state.range(0) * poses);
  state.counters["point_poses_per_s"] = benchmark::Counter(static_cast<double>(state.range(0) * poses),
                                                           benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_MatchingIndexReference)
    ->ArgNames({"points", "poses"})
    ->Args({2000, 100})
    ->Args({20000, 100})
    ->Unit(benchmark::kMillisecond);

/// Eq. 2 update: build the map frame (ray tracing) of one scan and apply it to the cached tiles.
void BM_MapFrameUpdate(benchmark::State& state) {
  const auto dir = std::filesystem::temp_directory_path() / "perennial_bench_map";
  std::filesystem::remove_all(dir);
  map::TileStore store = map::TileStore::create(dir, map::MapMetadata{});
  map::TileCache cache(store, map::TileCacheOptions{20, 64, false});
  cache.require_disc({0.0, 0.0}, 30.0);
  OccupancyVector scan;
  scan.points = scan_points(static_cast<int>(state.range(0)));
  std::size_t cells = 0, rays = 0;
  for (auto _ : state) {
    const map::MapFrame frame = map::build_map_frame(cache.grid(), scan, Pose2{0.3, 0.2, 0.1});
    const map::MapUpdateStats s = map::apply_map_frame(cache, frame);
    cells += s.hit_cells + s.free_cells;
    rays += s.rays;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["cells_per_s"] = benchmark::Counter(static_cast<double>(cells), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_MapFrameUpdate)->ArgName("points")->Arg(2000)->Arg(20000)->Unit(benchmark::kMillisecond);

}  // namespace
