// perennial map info MAP | perennial map export MAP --png FILE [--region XMIN,YMIN,XMAX,YMAX]
#include <fmt/format.h>

#include <iostream>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/map/map_summary.hpp"

namespace perennial::cli {
namespace {

struct MapArgs {
  std::string dir;
  std::string png;
  std::vector<double> region;
  bool mask = false;
  int downsample = 1;
};

void run_info(const MapArgs& a) {
  const map::TileStore store = map::TileStore::open(a.dir);
  const map::MapSummary s = map::summarize_map(store);
  const auto& g = store.metadata().grid;
  const GeoPoint& o = store.metadata().georeference.origin();
  const auto utm = store.metadata().georeference.origin_utm();
  fmt::print("map          {}\n", a.dir);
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
    rect = map::cell_rect_of_region(store.grid(), {a.region[0], a.region[1]}, {a.region[2], a.region[3]});
  } else {
    const map::MapSummary s = map::summarize_map(store);
    if (!s.extent) throw InputError(fmt::format("{}: the map has no tiles to export", a.dir));
    rect = *s.extent;
  }
  const io::RgbImage img = map::render_mosaic(store, rect, {a.mask, a.downsample});
  io::write_rgb_png(a.png, img);
  fmt::print("wrote {} ({}x{} pixels, {} m per pixel)\n", a.png, img.width, img.height,
             store.grid().resolution() * a.downsample);
}

const RegisterCommand kRegister([](CLI::App& app) {
  auto* map_cmd = app.add_subcommand("map", "Inspect and export tiled maps");
  map_cmd->require_subcommand(1);
  auto args = std::make_shared<MapArgs>();
  auto* info = map_cmd->add_subcommand("info", "Tiles, extent, cell statistics and memory of a map folder");
  info->add_option("MAP", args->dir, "Map folder (with map.yaml)")->required();
  info->callback([args] { run_info(*args); });
  auto* exp = map_cmd->add_subcommand("export", "Mosaic PNG of the whole map or a region (north up)");
  exp->add_option("MAP", args->dir, "Map folder (with map.yaml)")->required();
  exp->add_option("--png", args->png, "Output PNG file")->required();
  exp->add_option("--region", args->region, "XMIN,YMIN,XMAX,YMAX in metres (map frame)")->delimiter(',');
  exp->add_flag("--mask", args->mask, "Draw fixed-mask cells in red");
  exp->add_option("--downsample", args->downsample, "Cells per pixel side (mean)")->check(CLI::Range(1, 64));
  exp->callback([args] { run_export(*args); });
});

}  // namespace
}  // namespace perennial::cli
