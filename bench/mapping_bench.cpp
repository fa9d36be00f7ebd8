// Speed of the map building (issue #5, "time to build a day's map"): the whole build-map pipeline on a
// short simulated route (pcap decode, odometry+RTK filter, scan-to-scan chain, elastic geo-positioning,
// projection onto the tiles), and its stages one by one on the scans of that route: a map frame's
// reference grid (likelihood field + surfels), one scan-to-scan match, one scan-to-local-map sub-map, and
// the elastic chain's Gauss-Newton solve of a fixed-lag window.
//
// The day: PERENNIAL_BENCH_DAY (a day folder, e.g. out/sim/day-01; its first kBenchScans scans are used),
// else the first 40 m of day 1 of the default campaign (seed 1), simulated into a temporary folder once.
// Whole-build timings are wall time of one core per build (seconds); the stage timings are per call.
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <vector>

#include "perennial/filter/timed_pose.hpp"
#include "perennial/mapping/build_map.hpp"
#include "perennial/mapping/chain_smoother.hpp"
#include "perennial/matching/scan_to_scan.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"
#include "perennial/sensor/occupancy_vector_builder.hpp"
#include "perennial/sensor/velodyne/vlp16_pcap_reader.hpp"
#include "perennial/simulation/simulator.hpp"
#include "perennial/simulation/world.hpp"

namespace {

namespace fs = std::filesystem;
using namespace perennial;

constexpr std::size_t kBenchScans = 150;  ///< scans of a day folder given by PERENNIAL_BENCH_DAY

struct BenchDay {
  fs::path work;
  fs::path day;
  std::size_t max_scans = 0;           ///< 0: the whole (short) day
  std::vector<OccupancyVector> scans;  ///< first scans, motion-compensated at the true poses
  std::vector<Pose2> truth;            ///< true pose of each of them
};

/// Removes the bench's temporary folder when the program ends.
struct RemoveOnExit {
  fs::path dir;
  ~RemoveOnExit() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

const BenchDay& bench_day() {
  static const BenchDay d = [] {
    BenchDay b;
    b.work = fs::temp_directory_path() / fmt::format("perennial-mapping-bench-{}", ::getpid());
    fs::create_directories(b.work);
    if (const char* env = std::getenv("PERENNIAL_BENCH_DAY")) {
      b.day = env;
      b.max_scans = kBenchScans;
    } else {
      simulation::SimulationOptions so;  // the default campaign, its first day, the first 40 m
      so.days = 1;
      so.max_route_length_m = 40.0;
      simulation::simulate_campaign(simulation::default_world(), so, b.work / "sim");
      b.day = b.work / "sim" / "day-01";
    }
    const sensor::DayDataset ds = sensor::load_day_dataset(b.day);
    const sensor::DayRecordings rec = sensor::load_day_recordings(ds);
    std::vector<filter::TimedPose> tp;
    for (const sensor::TruePose& p : rec.true_pose) tp.push_back({p.stamp, {p.x, p.y, p.yaw}});
    const filter::Trajectory truth = filter::build_trajectory(tp).trajectory;
    const sensor::OccupancyVectorBuilder ovb(mapping::BuildMapOptions::default_occupancy(),
                                             ds.T_car_lidar.isometry());
    sensor::Vlp16PcapReader reader(ds.files.lidar_pcap);
    const auto pose_at = [&truth](double t) { return *truth.at(t, filter::Extrapolation::kClamp); };
    while (auto rev = reader.next()) {
      if (!rev->complete) continue;
      b.scans.push_back(ovb.build(*rev, pose_at));
      b.truth.push_back(pose_at(b.scans.back().stamp));
      if (b.scans.size() >= 40) break;
    }
    return b;
  }();
  static const RemoveOnExit cleanup{d.work};
  return d;
}

/// The whole pipeline; arg 0: 1 = elastic chain (default), 0 = the paper's rigid buffers; arg 1: project
/// onto tiles (1) or poses only (0).
void BM_BuildMapShortRoute(benchmark::State& state) {
  const BenchDay& d = bench_day();
  mapping::BuildMapOptions o;
  o.max_scans = d.max_scans;
  o.builder.geopositioning =
      state.range(0) ? mapping::Geopositioning::kElasticChain : mapping::Geopositioning::kRigidBuffers;
  const bool project = state.range(1) != 0;
  std::size_t scans = 0;
  double seconds = 0.0;
  for (auto _ : state) {
    const fs::path map_dir = d.work / "map";
    fs::remove_all(map_dir);
    const mapping::BuildMapReport r = mapping::build_map_from_day(d.day, project ? map_dir : fs::path{}, o);
    scans = r.builder.scans;
    seconds += r.seconds;
    benchmark::DoNotOptimize(r.poses.data());
  }
  state.counters["scans"] = static_cast<double>(scans);
  state.counters["scans/s"] = benchmark::Counter(
      static_cast<double>(scans) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["s/build"] = seconds / static_cast<double>(state.iterations());
}
BENCHMARK(BM_BuildMapShortRoute)
    ->ArgNames({"elastic", "project"})
    ->Args({1, 1})
    ->Args({0, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kSecond)
    ->Iterations(2)
    ->UseRealTime();

void BM_ReferenceFrameBuild(benchmark::State& state) {
  const BenchDay& d = bench_day();
  const matching::ScanToScanOptions o;
  std::size_t i = 0;
  for (auto _ : state) {
    const matching::ReferenceFrame f = matching::ReferenceFrame::build(d.scans[i++ % d.scans.size()], o);
    benchmark::DoNotOptimize(f.grid().width());
  }
  state.counters["points"] = static_cast<double>(d.scans.front().points.size());
}
BENCHMARK(BM_ReferenceFrameBuild)->Unit(benchmark::kMillisecond);

/// One link of the chain: scan i + 1 on the frame of scan i, from the true relative motion disturbed.
void BM_ScanToScanMatch(benchmark::State& state) {
  const BenchDay& d = bench_day();
  const matching::ScanToScanMatcher matcher;
  std::vector<matching::ReferenceFrame> refs;
  for (std::size_t i = 0; i + 1 < d.scans.size(); ++i)
    refs.push_back(matching::ReferenceFrame::build(d.scans[i], matcher.options()));
  std::mt19937_64 rng(1);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.01 * 0.01).asDiagonal();
  std::size_t i = 0, accepted = 0, n = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % refs.size();
    const Pose2 rel = d.truth[k].inverse().compose(d.truth[k + 1]);
    const Pose2 predicted{rel.x + 0.03, rel.y - 0.02, rel.yaw + 0.004};
    const matching::MatchResult r = matcher.match(refs[k], d.scans[k + 1], predicted, cov, rng);
    accepted += r.accepted ? 1 : 0;
    ++n;
  }
  state.counters["accepted"] = static_cast<double>(accepted) / static_cast<double>(n);
}
BENCHMARK(BM_ScanToScanMatch)->Unit(benchmark::kMillisecond);

/// The scan-to-local-map sub-map of arg keyframes (its rebuild each time a keyframe is added).
void BM_LocalMapBuild(benchmark::State& state) {
  const BenchDay& d = bench_day();
  const auto k = static_cast<std::size_t>(state.range(0));
  OccupancyVector merged;
  const Pose2 inv = d.truth[k - 1].inverse();
  for (std::size_t j = 0; j < k && j < d.scans.size(); ++j) {
    const Pose2 T = inv.compose(d.truth[j]);
    for (const Point2f& p : d.scans[j].points) {
      const Vec2 q = T.apply({p.x, p.y});
      merged.points.push_back({static_cast<float>(q.x), static_cast<float>(q.y)});
    }
  }
  const matching::ScanToScanOptions o;
  for (auto _ : state) {
    const matching::ReferenceFrame f = matching::ReferenceFrame::build(merged, o);
    benchmark::DoNotOptimize(f.grid().width());
  }
  state.counters["points"] = static_cast<double>(merged.points.size());
}
BENCHMARK(BM_LocalMapBuild)->Arg(5)->Arg(10)->Unit(benchmark::kMillisecond);

/// The elastic chain's solve of a fixed-lag window: arg frames 0.46 m apart (day 1's spacing), a fix
/// every 10 frames (1 Hz at 10 Hz scans), links with 1 mm noise, fixes with 2 cm noise.
void BM_SmoothChainWindow(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Pose2> truth, guess;
  std::vector<double> stamps;
  std::vector<mapping::ChainLink> links;
  std::vector<std::optional<double>> headings;
  std::vector<mapping::ChainFix> fixes;
  for (std::size_t i = 0; i < n; ++i) {
    const double s = 0.46 * static_cast<double>(i);
    truth.push_back({s, 5.0 * std::sin(s / 30.0), std::atan(std::cos(s / 30.0) / 6.0)});
    stamps.push_back(0.1 * static_cast<double>(i));
    headings.emplace_back(truth.back().yaw + 0.01 * g(rng));
    if (i > 0) {
      const Pose2 rel = truth[i - 1].inverse().compose(truth[i]);
      links.push_back(
          {{rel.x + 0.001 * g(rng), rel.y + 0.001 * g(rng), rel.yaw + 1e-4 * g(rng)}, {0.003, 0.003, 1e-4}});
    }
    if (i % 10 == 0)
      fixes.push_back(
          {stamps.back(), {truth.back().x + 0.02 * g(rng), truth.back().y + 0.02 * g(rng)}, 4e-4});
  }
  guess.push_back(truth.front());
  for (const mapping::ChainLink& l : links) guess.push_back(guess.back().compose(l.T_prev_cur));
  for (auto _ : state) {
    const mapping::ChainSmootherResult r =
        mapping::smooth_chain(guess, stamps, links, headings, fixes, Vec2{0.0, 0.0}, false);
    benchmark::DoNotOptimize(r.poses.data());
  }
}
BENCHMARK(BM_SmoothChainWindow)->Arg(320)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace
