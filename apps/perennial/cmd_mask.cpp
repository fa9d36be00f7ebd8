// perennial mask from-geojson MAP FILE: rasterises a fixed-structure GeoJSON onto the map's mask tiles.
#include <fmt/format.h>

#include "command_registry.hpp"
#include "perennial/map/fixed_mask.hpp"

namespace perennial::cli {
namespace {

struct MaskArgs {
  std::string map_dir;
  std::string geojson;
  map::MaskRasterOptions options;
};

void run_from_geojson(const MaskArgs& a) {
  const map::TileStore store = map::TileStore::open(a.map_dir);
  const auto shapes = map::read_mask_geojson(a.geojson, store.metadata().georeference);
  const map::MaskRasterStats s = map::rasterize_mask(store, shapes, a.options);
  fmt::print("{}: {} shapes -> {} fixed cells in {} mask tiles of {}\n", a.geojson, s.shapes, s.fixed_cells,
             s.tiles, a.map_dir);
}

const RegisterCommand kRegister([](CLI::App& app) {
  auto* mask = app.add_subcommand("mask", "Fixed-structure masks (paper section V-B)");
  mask->require_subcommand(1);
  auto args = std::make_shared<MaskArgs>();
  auto* geo = mask->add_subcommand(
      "from-geojson", "Rasterise polygons, lines (width_m) and points (radius_m) of a GeoJSON file");
  geo->add_option("MAP", args->map_dir, "Map folder (with map.yaml)")->required();
  geo->add_option("FILE", args->geojson, "GeoJSON in WGS84 longitude/latitude")
      ->required()
      ->check(CLI::ExistingFile);
  geo->add_option("--grow", args->options.grow_m, "Dilate every shape by this many metres")
      ->capture_default_str();
  geo->add_option("--point-radius", args->options.default_radius_m, "Radius of Points without radius_m [m]")
      ->capture_default_str();
  geo->add_option("--line-width", args->options.default_width_m, "Width of LineStrings without width_m [m]")
      ->capture_default_str();
  geo->add_flag("--replace", args->options.replace, "Clear the existing mask of the touched tiles first");
  geo->callback([args] { run_from_geojson(*args); });
});

}  // namespace
}  // namespace perennial::cli
