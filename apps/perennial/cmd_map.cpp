// perennial map info MAP | perennial map export MAP --png FILE [--region XMIN,YMIN,XMAX,YMAX]
// perennial map log MAP | map checkout MAP N --out DIR | map rollback MAP [N] | map prune MAP --keep K
// (generations of a map folder: docs/map-generations.md)
#include <fmt/format.h>

#include <iostream>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/map/map_export_region.hpp"
#include "perennial/map/map_generations.hpp"
#include "perennial/map/map_summary.hpp"

namespace perennial::cli {
namespace {

struct MapArgs {
  std::string dir;
  std::string png;
  std::vector<double> region;
  bool mask = false;
  int downsample = 1;
  std::int64_t generation = -1;  ///< checkout: the generation; rollback: the target (-1: HEAD's parent)
  std::string out;
  int keep = 1;
  bool wait = false;
};

void run_info(const MapArgs& a) {
  const map::TileStore store = map::TileStore::open(a.dir);
  const map::MapSummary s = map::summarize_map(store);
  const auto& g = store.metadata().grid;
  const GeoPoint& o = store.metadata().georeference.origin();
  const auto utm = store.metadata().georeference.origin_utm();
  fmt::print("map          {}\n", a.dir);
  fmt::print("generation   {}{}\n", store.generation(),
             store.generation() == 0 ? " (no generations yet)" : "");
  fmt::print("origin       lat {:.8f} lon {:.8f} alt {:.2f} m (UTM {}{} E {:.2f} N {:.2f})\n", o.latitude_deg,
             o.longitude_deg, o.altitude_m, utm.zone, utm.northern ? 'N' : 'S', utm.easting, utm.northing);
  fmt::print("tiles        {} occupancy, {} mask ({} m, {} m cells, {}x{} cells each)\n", s.tiles,
             s.mask_tiles, g.tile_size_m, g.resolution_m, g.cells_per_side(), g.cells_per_side());
  if (s.extent) {
    const double r = g.resolution_m;
    fmt::print("extent       x [{:.1f}, {:.1f}] m, y [{:.1f}, {:.1f}] m ({:.0f} x {:.0f} m)\n",
               static_cast<double>(s.extent->min.x) * r, static_cast<double>(s.extent->max.x + 1) * r,
               static_cast<double>(s.extent->min.y) * r, static_cast<double>(s.extent->max.y + 1) * r,
               static_cast<double>(s.extent->width()) * r, static_cast<double>(s.extent->height()) * r);
  } else {
    fmt::print("extent       (empty map)\n");
  }
  const double total = static_cast<double>(s.cells_occupied + s.cells_free + s.cells_unknown);
  const auto pct = [&](std::uint64_t c) { return total > 0 ? 100.0 * static_cast<double>(c) / total : 0.0; };
  fmt::print("cells        {:.1f}% occupied, {:.1f}% free, {:.1f}% unknown, {} fixed\n",
             pct(s.cells_occupied), pct(s.cells_free), pct(s.cells_unknown), s.cells_fixed);
  fmt::print("memory       {:.2f} MB on disk, {:.2f} MB in memory when all tiles are loaded\n",
             static_cast<double>(s.bytes_on_disk) / 1e6, static_cast<double>(s.bytes_in_memory) / 1e6);
}

void run_export(const MapArgs& a) {
  const map::TileStore store = map::TileStore::open(a.dir);
  map::CellRect rect;
  if (!a.region.empty()) {
    if (a.region.size() != 4) throw OptionsError("--region takes XMIN,YMIN,XMAX,YMAX in metres");
    rect = map::checked_export_region(store.grid(), {a.region[0], a.region[1]}, {a.region[2], a.region[3]},
                                      a.downsample);
  } else {
    const map::MapSummary s = map::summarize_map(store);
    if (!s.extent) throw InputError(fmt::format("{}: the map has no tiles to export", a.dir));
    rect = *s.extent;
    const double cells = static_cast<double>(rect.width()) * static_cast<double>(rect.height());
    if (cells > map::kMaxExportCells)
      throw OptionsError(
          fmt::format("{}: the map spans {} x {} cells ({:.3g} cells); at most {:.0f} million: give "
                      "--region",
                      a.dir, rect.width(), rect.height(), cells, map::kMaxExportCells / 1e6));
  }
  const io::RgbImage img = map::render_mosaic(store, rect, {a.mask, a.downsample});
  io::write_rgb_png(a.png, img);
  fmt::print("wrote {} ({}x{} pixels, {} m per pixel)\n", a.png, img.width, img.height,
             store.grid().resolution() * a.downsample);
}

void run_log(const MapArgs& a) {
  const map::TileStore store = map::TileStore::open(a.dir);  // checks map.yaml
  const auto head = store.generation();
  fmt::print("{:>5}  {:<20}  {:<24}  {:<14}  {:>7}  {:>7}  {:>12}\n", "gen", "date", "drive", "mode", "tiles",
             "written", "cells chg.");
  for (const map::GenerationInfo& g : map::list_generations(a.dir)) {
    std::string mode = g.mode;
    if (g.rollback_of >= 0) mode = fmt::format("rollback {}->{}", g.rollback_of, g.parent);
    fmt::print("{:>5}  {:<20}  {:<24}  {:<14}  {:>7}  {:>7}  {:>12}{}\n", g.generation,
               g.date.empty() ? "-" : g.date, g.drive.empty() ? "-" : g.drive, mode, g.tiles, g.tiles_written,
               g.cells_changed, g.generation == head ? "  <- HEAD" : "");
  }
}

void run_checkout(const MapArgs& a) {
  (void)map::TileStore::open(a.dir);
  map::checkout_map(a.dir, a.generation, a.out);
  fmt::print("wrote generation {} of {} to {}\n", a.generation, a.dir, a.out);
}

void run_rollback(const MapArgs& a) {
  (void)map::TileStore::open(a.dir);
  const std::optional<std::int64_t> target =
      a.generation >= 0 ? std::optional<std::int64_t>(a.generation) : std::nullopt;
  const std::int64_t g = map::rollback_map(a.dir, target, a.wait);
  const map::Generation made = map::read_generation(a.dir, g);
  fmt::print("HEAD is now generation {} (the tiles of generation {}); nothing was deleted\n", g,
             made.info.parent);
}

void run_prune(const MapArgs& a) {
  (void)map::TileStore::open(a.dir);
  const map::PruneStats s = map::prune_map(a.dir, a.keep, a.wait);
  fmt::print("removed {} generations, {} files ({:.2f} MB)\n", s.generations_removed, s.files_removed,
             static_cast<double>(s.bytes_removed) / 1e6);
}

const RegisterCommand kRegisterMap([](CLI::App& app) {
  auto* map_cmd = app.add_subcommand("map", "Inspect and export tiled maps");
  map_cmd->require_subcommand(1);
  auto args = std::make_shared<MapArgs>();
  auto* info = map_cmd->add_subcommand("info", "Tiles, extent, cell statistics and memory of a map folder");
  info->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  info->callback([args] { run_info(*args); });
  auto* exp = map_cmd->add_subcommand("export", "Mosaic PNG of the whole map or a region (north up)");
  exp->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  exp->add_option("--png", args->png, "Output PNG file")->required();
  exp->add_option("--region", args->region, "XMIN,YMIN,XMAX,YMAX in metres (map frame)")->delimiter(',');
  exp->add_flag("--mask", args->mask, "Draw fixed-mask cells in red");
  exp->add_option("--downsample", args->downsample, "Cells per pixel side (mean)")->check(CLI::Range(1, 64));
  exp->callback([args] { run_export(*args); });
  auto* log = map_cmd->add_subcommand("log", "The map's generations (one per drive that updated it)");
  log->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  log->callback([args] { run_log(*args); });
  auto* co = map_cmd->add_subcommand("checkout", "Write one generation of the map as a plain map folder");
  co->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  co->add_option("N", args->generation, "Generation (see map log)")
      ->required()
      ->check(perennial::cli::non_negative_integer());
  co->add_option("--out", args->out, "New map folder (must not exist or be empty)")->required();
  co->callback([args] { run_checkout(*args); });
  auto* rb = map_cmd->add_subcommand("rollback", "Make HEAD a new generation holding an older one's tiles");
  rb->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  rb->add_option("N", args->generation, "Generation to go back to (default: the parent of HEAD's drive)")
      ->check(perennial::cli::non_negative_integer());
  rb->add_flag("--wait", args->wait, "Wait for another writer of the map instead of failing");
  rb->callback([args] { run_rollback(*args); });
  auto* pr = map_cmd->add_subcommand("prune", "Remove old generations and the files only they use");
  pr->add_option("MAP,--map", args->dir, "Map folder (with map.yaml)")->required();
  pr->add_option("--keep", args->keep, "Generations to keep (HEAD included)")
      ->required()
      ->check(CLI::Range(1, 1000000));
  pr->add_flag("--wait", args->wait, "Wait for another writer of the map instead of failing");
  pr->callback([args] { run_prune(*args); });
});

}  // namespace
}  // namespace perennial::cli
