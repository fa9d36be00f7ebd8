#include "perennial/localization/drive.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <set>

#include "perennial/core/error.hpp"
#include "perennial/filter/odometry.hpp"
#include "perennial/filter/trajectory.hpp"
#include "perennial/localization/day_inputs.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::localization {
namespace {

double process_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace

void check_drive_belongs_to_map(const DayInputs& in, const map::TileStore& store) {
  const std::string map_name = store.directory().string();
  if (store.list().empty())
    throw InputError(
        fmt::format("{}: the map has no tile: nothing to localize on (build one with build-map)", map_name));
  // The recording's GPS and truth are in its own local frame; the map's tiles in the map's. Different
  // origins would put every fix, and so every update, that far off.
  if (in.origin) {
    const Georeference& map_geo = store.metadata().georeference;
    const EnuPoint d = map_geo.to_local(*in.origin);
    const double off = std::hypot(d.east, d.north);
    if (off > kMaxOriginOffsetM || std::abs(d.up) > 100.0)
      throw InputError(
          fmt::format("{}: its georeference ({:.7f}, {:.7f}) is {:.2f} m from the map's origin ({:.7f}, "
                      "{:.7f}) in {}: the drive "
                      "is not in the map's frame",
                      in.directory.string(), in.origin->latitude_deg, in.origin->longitude_deg, off,
                      map_geo.origin().latitude_deg, map_geo.origin().longitude_deg, map_name));
  }
  // A drive that never comes near a tile of the map does not belong to it.
  if (in.rtk && !in.rtk->empty()) {
    const auto tiles = store.list();
    const std::set<map::TileKey> present(tiles.begin(), tiles.end());
    bool overlaps = false;
    for (std::size_t i = 0; i < in.rtk->size() && !overlaps; i += 10) {
      const Pose2& p = (*in.rtk)[i].pose;
      overlaps = present.count(store.grid().tile_of(Vec2{p.x, p.y})) > 0;
    }
    if (!overlaps)
      throw InputError(fmt::format("{}: the drive's GPS path does not cross any of the {} tiles of {}",
                                   in.directory.string(), tiles.size(), map_name));
  }
}

DriveResult localize_day(const DayInputs& in, const std::filesystem::path& map_dir,
                         const DriveOptions& options) {
  using Clock = std::chrono::steady_clock;
  const auto wall_start = Clock::now();
  const double cpu_start = process_cpu_seconds();
  options.localizer.validate();
  DriveResult result;
  DriveSummary& s = result.summary;
  s.day = in.name;
  s.update_mode = to_string(options.localizer.update);
  s.truth_source = in.truth_source;
  s.matcher = matching::to_string(options.localizer.matcher_kind);
  s.score_kind = matching::score_name(options.localizer.matcher_kind);
  s.ground_truth_rms_m = in.rtk_rms_vs_truth_m;
  s.warnings = in.warnings;
  s.pcap_packets_skipped = in.pcap_packets_skipped;
  s.pcap_gaps = in.pcap_gaps;
  s.scans_time_backwards = in.scans_time_backwards;

  // The map, paged through the cache; a read-only run never writes tiles.
  const bool updates = options.localizer.update != UpdateMode::kNone;
  map::TileStore store = !options.map_generation ? map::TileStore::open(map_dir)
                         : updates ? map::TileStore::open_to_update_from(map_dir, *options.map_generation)
                                   : map::TileStore::open(map_dir, *options.map_generation);
  check_drive_belongs_to_map(in, store);
  map::TileCacheOptions cache_options = options.localizer.cache;
  cache_options.write_back = updates;
  map::TileCache cache(store, cache_options);
  cache.set_commit_info({in.name, to_string(options.localizer.update)});  // perennial map log
  s.map_generation_read = cache.generation();  // a writer's cache is at HEAD, read under the lock

  std::optional<Localizer> localizer;
  double previous_stamp = 0.0;
  const double t_begin = in.scans.stamp(0), t_end = in.scans.stamp(in.scans.size() - 1);
  double last_progress = -1.0;
  double on_demand_s = 0.0;  // making the occupancy vectors of the matched revolutions
  for (std::size_t k = 0; k < in.scans.size(); ++k) {
    const double stamp = in.scans.stamp(k);
    if (!localizer) {
      Pose2 start;
      if (options.initial_pose) {
        start = options.initial_pose->pose;
        if (stamp < options.initial_pose->stamp) continue;  // scans before the given start are skipped
      } else if (in.rtk && in.rtk->at(stamp)) {
        start = *in.rtk->at(stamp);
      } else if (in.rtk) {
        continue;  // the RTK filter has not started yet: wait for it
      } else {
        throw InputError(
            fmt::format("{}: no GPS fix and no initial pose: localize needs one (--initial-pose)",
                        in.directory.string()));
      }
      // The start is only as good as the RTK filter there (its heading converges while the car moves):
      // the filter starts with that uncertainty, so the first matches are not refused by the gate.
      LocalizerOptions lo = options.localizer;
      if (!options.initial_pose && in.rtk && in.rtk->has_covariance())
        if (const auto P = in.rtk->covariance_at(stamp))
          for (int i = 0; i < 3; ++i)
            lo.initial_covariance(i, i) = std::max(lo.initial_covariance(i, i), (*P)(i, i));
      localizer.emplace(cache, lo, start, stamp);
      previous_stamp = stamp;
    }
    localizer->predict(filter::increment_between(in.odometry, previous_stamp, stamp));
    previous_stamp = stamp;
    std::optional<PositionHint> hint;
    if (options.gps_hints && in.rtk)
      if (const auto p = in.rtk->at(stamp)) {
        const auto P = in.rtk->covariance_at(stamp);
        hint =
            PositionHint{{p->x, p->y}, P ? std::sqrt(std::max(0.5 * ((*P)(0, 0) + (*P)(1, 1)), 0.0)) : 1.0};
      }
    // Only a revolution whose points are used is decoded (in.scans makes it on first access); the others
    // take the same outcome from their stamp alone.
    std::shared_ptr<const OccupancyVector> scan;
    if (localizer->scan_due(stamp)) {
      const auto t_scan = Clock::now();
      scan = in.scans.get(k);
      on_demand_s += std::chrono::duration<double>(Clock::now() - t_scan).count();
    }
    const ScanOutcome o =
        scan != nullptr ? localizer->process(*scan, hint) : localizer->process_without_points(stamp);
    ScanRecord r;
    r.stamp = o.stamp;
    r.estimate = o.estimate;
    r.score = o.score;
    r.matched = o.matched;
    r.accepted = o.accepted;
    r.map_updated = o.map_updated;
    r.state = o.state;
    if (in.truth) r.truth = in.truth->at(o.stamp);
    if (r.truth) r.error = evaluation::pose_error(r.estimate, *r.truth);
    result.records.push_back(r);
    if (options.progress) {
      const double f = (stamp - t_begin) / std::max(t_end - t_begin, 1e-9);
      if (f - last_progress >= 0.02) {
        options.progress(f);
        last_progress = f;
      }
    }
  }
  if (!localizer)
    throw InputError(
        fmt::format("{}: the drive never reached its start (no RTK pose or scans before --initial-pose)",
                    in.directory.string()));
  localizer->finish(result.records.empty() ? 0.0 : result.records.back().stamp);
  s.lost_events = localizer->lost_events();
  const auto t_flush = Clock::now();
  cache.flush();  // atomic tile writes; a failure throws here with the file named
  if (cache.generation() != s.map_generation_read) s.map_generation_committed = cache.generation();
  s.stage_seconds.push_back({"recordings, odometry, RTK filter", in.read_seconds});
  s.stage_seconds.push_back({"read pcap, occupancy vectors", in.decode_seconds});
  s.stage_seconds.push_back({"occupancy vectors on demand", on_demand_s});
  s.stage_seconds.push_back({"occupancy vector thinning", localizer->stage_times().occupancy_vector});
  s.stage_seconds.push_back({options.localizer.matcher_kind == matching::MatcherKind::kLikelihoodField
                                 ? "sub-maps, likelihood fields"
                                 : "sub-maps",
                             localizer->stage_times().sub_map});
  s.stage_seconds.push_back({"matching", localizer->stage_times().matching});
  s.stage_seconds.push_back({"map update", localizer->stage_times().map_update});
  s.stage_seconds.push_back({"recovery (wide search)", localizer->stage_times().recovery});
  s.stage_seconds.push_back(
      {"tile write-back", std::chrono::duration<double>(Clock::now() - t_flush).count()});

  // Summary.
  s.scans = result.records.size();
  s.counters = localizer->counters();
  s.sub_maps_assembled = localizer->sub_maps_assembled();
  std::vector<double> lat, lon, yaw;
  for (const auto& r : result.records) {
    if (!r.truth) continue;
    lat.push_back(r.error.lateral);
    lon.push_back(r.error.longitudinal);
    yaw.push_back(r.error.yaw * 180.0 / M_PI);
    s.max_abs_error_m = std::max(s.max_abs_error_m, std::hypot(r.error.lateral, r.error.longitudinal));
  }
  s.lateral = evaluation::summarize(lat);
  s.longitudinal = evaluation::summarize(lon);
  s.yaw_deg = evaluation::summarize(yaw);
  s.diverged = s.max_abs_error_m > options.localizer.divergence_m;
  if (!result.records.empty())
    s.drive_duration_s = result.records.back().stamp - result.records.front().stamp;
  s.processing_s =
      in.read_seconds + in.decode_seconds + std::chrono::duration<double>(Clock::now() - wall_start).count();
  s.real_time_factor = s.processing_s > 0 ? s.drive_duration_s / s.processing_s : 0.0;
  s.cpu_time_s = in.read_cpu_seconds + in.decode_cpu_seconds + (process_cpu_seconds() - cpu_start);
  s.real_time_factor_cpu = s.cpu_time_s > 0 ? s.drive_duration_s / s.cpu_time_s : 0.0;
  return result;
}

DriveResult run_drive(const std::filesystem::path& map_dir, const std::filesystem::path& day_dir,
                      const DriveOptions& options) {
  DayInputs inputs = load_day_inputs(day_dir, options.localizer, options.ground_truth);
  inputs.scans.set_keep(false);  // each scan is read once: memory bounded by the map, not the drive
  return localize_day(inputs, map_dir, options);
}

}  // namespace perennial::localization
