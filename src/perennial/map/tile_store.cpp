#include "perennial/map/tile_store.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <set>

#include "perennial/core/error.hpp"
#include "perennial/io/png_image.hpp"
#include "perennial/map/tile_codec.hpp"

namespace perennial::map {
namespace fs = std::filesystem;

TileStore::TileStore(fs::path dir, MapMetadata metadata)
    : dir_(std::move(dir)), metadata_(std::move(metadata)), grid_(metadata_.grid) {}

TileStore TileStore::create(const fs::path& dir, const MapMetadata& metadata) {
  metadata.grid.validate();
  const fs::path manifest = dir / "map.yaml";
  if (fs::exists(manifest)) {
    TileStore existing = open(dir);
    const auto& g = existing.metadata().grid;
    if (std::abs(g.tile_size_m - metadata.grid.tile_size_m) > 1e-9 ||
        std::abs(g.resolution_m - metadata.grid.resolution_m) > 1e-9)
      throw OptionsError(fmt::format("{}: holds a map of {} m tiles / {} m cells, not {} / {}", dir.string(),
                                     g.tile_size_m, g.resolution_m, metadata.grid.tile_size_m,
                                     metadata.grid.resolution_m));
    return existing;
  }
  fs::create_directories(dir / "tiles");
  fs::create_directories(dir / "mask");
  write_map_metadata(manifest, metadata);
  return TileStore(dir, metadata);
}

TileStore TileStore::open(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(fmt::format("{}: no such map folder", dir.string()));
  TileStore store(dir, read_map_metadata(dir / "map.yaml"));
  fs::create_directories(dir / "tiles");
  fs::create_directories(dir / "mask");
  return store;
}

fs::path TileStore::occupancy_path(TileKey k) const {
  return dir_ / "tiles" / fmt::format("tile_{}_{}.png", k.x, k.y);
}
fs::path TileStore::mask_path(TileKey k) const {
  return dir_ / "mask" / fmt::format("mask_{}_{}.png", k.x, k.y);
}

namespace {

/// Reads a tile-sized image and converts rows (row 0 = north) into the tile's south-up layout.
std::vector<std::uint8_t> read_layer(const fs::path& path, int side, std::uint8_t (*decode)(std::uint8_t)) {
  const io::GrayImage img = io::read_gray_png(path);
  if (img.width != side || img.height != side)
    throw InputError(fmt::format("{}: tile is {}x{} pixels, the map's tiles are {}x{}", path.string(),
                                 img.width, img.height, side, side));
  std::vector<std::uint8_t> layer(static_cast<std::size_t>(side) * side);
  for (int row = 0; row < side; ++row) {
    const int y = side - 1 - row;
    for (int x = 0; x < side; ++x)
      layer[static_cast<std::size_t>(y) * side + x] =
          decode(img.pixels[static_cast<std::size_t>(row) * side + x]);
  }
  return layer;
}

io::GrayImage to_image(const std::vector<std::uint8_t>& layer, int side,
                       std::uint8_t (*encode)(std::uint8_t)) {
  io::GrayImage img{side, side, std::vector<std::uint8_t>(layer.size())};
  for (int row = 0; row < side; ++row) {
    const int y = side - 1 - row;
    for (int x = 0; x < side; ++x)
      img.pixels[static_cast<std::size_t>(row) * side + x] =
          encode(layer[static_cast<std::size_t>(y) * side + x]);
  }
  return img;
}

std::uint8_t decode_occupancy(std::uint8_t p) { return pixel_to_occupancy(p); }
std::uint8_t encode_occupancy(std::uint8_t v) { return occupancy_to_pixel(v); }
std::uint8_t decode_mask(std::uint8_t p) { return pixel_to_mask(p); }
std::uint8_t encode_mask(std::uint8_t v) { return mask_to_pixel(v); }

}  // namespace

std::optional<Tile> TileStore::load(TileKey key) const {
  const fs::path occ = occupancy_path(key);
  const fs::path mask = mask_path(key);
  const bool has_occ = fs::exists(occ);
  const bool has_mask = fs::exists(mask);
  if (!has_occ && !has_mask) return std::nullopt;
  const int side = grid_.cells_per_side();
  Tile tile = Tile::unknown(key, side);
  if (has_occ) tile.occupancy = read_layer(occ, side, decode_occupancy);
  if (has_mask) tile.fixed = read_layer(mask, side, decode_mask);
  return tile;
}

void TileStore::save(const Tile& tile) const {
  save_occupancy(tile);
  if (tile.has_mask()) save_mask(tile);
}

void TileStore::save_occupancy(const Tile& tile) const {
  const int side = grid_.cells_per_side();
  if (tile.side != side || tile.occupancy.size() != static_cast<std::size_t>(side) * side)
    throw std::logic_error(fmt::format("tile ({}, {}) has {} cells per side, the map {}", tile.key.x,
                                       tile.key.y, tile.side, side));
  io::write_gray_png(occupancy_path(tile.key), to_image(tile.occupancy, side, encode_occupancy));
}

void TileStore::save_mask(const Tile& tile) const {
  if (!tile.has_mask()) return;
  io::write_gray_png(mask_path(tile.key), to_image(tile.fixed, tile.side, encode_mask));
}

std::vector<TileKey> TileStore::list() const {
  std::set<TileKey> keys;
  for (const char* sub : {"tiles", "mask"}) {
    const fs::path d = dir_ / sub;
    if (!fs::is_directory(d)) continue;
    for (const auto& entry : fs::directory_iterator(d)) {
      const std::string name = entry.path().filename().string();
      int x = 0, y = 0;
      char tail = 0;
      if ((std::sscanf(name.c_str(), "tile_%d_%d.pn%c", &x, &y, &tail) == 3 ||
           std::sscanf(name.c_str(), "mask_%d_%d.pn%c", &x, &y, &tail) == 3) &&
          tail == 'g' && name.ends_with(".png"))
        keys.insert({x, y});
    }
  }
  return {keys.begin(), keys.end()};
}

}  // namespace perennial::map
