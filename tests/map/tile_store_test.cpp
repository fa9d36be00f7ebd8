#include "perennial/map/tile_store.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <string>
#include <utility>
#include <vector>

#include "perennial/core/error.hpp"
#include "perennial/io/atomic_file.hpp"
#include "perennial/io/png_image.hpp"
#include "perennial/map/tile_codec.hpp"
#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

namespace fs = std::filesystem;

Tile patterned_tile(TileKey key, int side) {
  Tile t = Tile::unknown(key, side);
  for (std::size_t i = 0; i < t.occupancy.size(); ++i)
    t.occupancy[i] = static_cast<std::uint8_t>((i * 7) % 101);
  t.ensure_mask();
  for (std::size_t i = 0; i < t.fixed.size(); i += 13) t.fixed[i] = 1;
  return t;
}

TEST(TileCodec, EveryValueRoundTripsThroughItsPixel) {
  for (int v = 0; v <= 100; ++v)
    EXPECT_EQ(pixel_to_occupancy(occupancy_to_pixel(static_cast<std::uint8_t>(v))), v);
  EXPECT_EQ(occupancy_to_pixel(0), 255);   // free is white
  EXPECT_EQ(occupancy_to_pixel(100), 0);   // occupied is black
  EXPECT_EQ(occupancy_to_pixel(50), 127);  // unknown is mid grey
  EXPECT_EQ(mask_to_pixel(1), 0);          // fixed is black
}

TEST(TileStore, TilesAndMasksRoundTripWithNegativeKeys) {
  testing::TempDir dir("store");
  TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  const Tile a = patterned_tile({-3, 2}, 300);
  store.save(a);
  const auto b = store.load({-3, 2});
  ASSERT_TRUE(b.has_value());
  EXPECT_EQ(b->occupancy, a.occupancy);
  EXPECT_EQ(b->fixed, a.fixed);
  EXPECT_FALSE(store.load({5, 5}).has_value());
  EXPECT_EQ(store.list(), (std::vector<TileKey>{{-3, 2}}));
  // The PNG is north-up: the tile's last row (north edge) is the image's first row.
  const io::GrayImage img = io::read_gray_png(store.occupancy_path({-3, 2}));
  EXPECT_EQ(img.pixels[0], occupancy_to_pixel(a.occupancy[299 * 300]));
}

TEST(TileStore, MetadataRoundTripsAndAcceptsUtmOrigin) {
  testing::TempDir dir("meta");
  MapMetadata m;
  m.georeference = Georeference(GeoPoint{47.25, -1.55, 35.0});
  m.grid = TileGridOptions{20.0, 0.05};
  TileStore::create(dir.path / "map", m);
  const TileStore opened = TileStore::open(dir.path / "map");
  EXPECT_NEAR(opened.metadata().georeference.origin().latitude_deg, 47.25, 1e-10);
  EXPECT_EQ(opened.grid().cells_per_side(), 400);
  // A user-written manifest with a UTM origin.
  fs::create_directories(dir.path / "utm");
  const auto utm = m.georeference.origin_utm();
  std::ofstream(dir.path / "utm" / "map.yaml")
      << std::setprecision(12) << "tile_size_m: 30\nresolution_m: 0.1\ngeoreference:\n  origin_utm:\n"
      << "    zone: " << utm.zone << "\n    hemisphere: north\n"
      << "    easting_m: " << utm.easting << "\n    northing_m: " << utm.northing << "\n";
  const TileStore u = TileStore::open(dir.path / "utm");
  EXPECT_NEAR(u.metadata().georeference.origin().longitude_deg, -1.55, 1e-7);
  // Reopening with another geometry is refused rather than mixing tile sizes.
  EXPECT_THROW(TileStore::create(dir.path / "map", MapMetadata{}), OptionsError);
}

TEST(TileStore, MissingOrBrokenManifestIsAClearError) {
  testing::TempDir dir("manifest");
  try {
    TileStore::open(dir.path);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("map.yaml"), std::string::npos);
  }
  std::ofstream(dir.path / "map.yaml") << "tile_size_m: 30\n";
  EXPECT_THROW(TileStore::open(dir.path), InputError);
}

// Found by fuzzing (fuzz_map_yaml): a georeference that is a scalar made yaml-cpp throw YAML::BadSubscript
// out of read_map_metadata; an origin off the globe or an impossible UTM zone is refused too.
TEST(TileStore, ManifestWithBadGeoreferenceIsAnErrorNamingTheFile) {
  testing::TempDir dir("bad_georeference");
  const std::string head = "tile_size_m: 30\nresolution_m: 0.1\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"georeference: \"frame ENU\"\n", "map.yaml:3: field 'georeference' is not a map"},
      {"georeference:\n  origin: [1, 2]\n", "map.yaml:4: field 'origin' is not a map"},
      {"georeference:\n  origin: {latitude_deg: 95, longitude_deg: 0}\n", "field 'latitude_deg' is 95"},
      {"georeference:\n  origin: {latitude_deg: .nan, longitude_deg: 0}\n", "field 'latitude_deg' is nan"},
      {"georeference:\n  origin_utm: {zone: 99, hemisphere: north, easting_m: 5e5, northing_m: 5e6}\n",
       "origin_utm is not a valid UTM position"},
  };
  for (const auto& [text, needle] : cases) {
    std::ofstream(dir.path / "map.yaml") << head << text;
    try {
      (void)read_map_metadata(dir.path / "map.yaml");
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  }
}

TEST(TileStore, CorruptTruncatedOrWrongSizeTileIsAnErrorNamingTheFile) {
  testing::TempDir dir("corrupt");
  TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  store.save(patterned_tile({0, 0}, 300));
  const fs::path file = store.occupancy_path({0, 0});
  const auto size = fs::file_size(file);
  const auto expect_error_naming_file = [&](TileKey key) {
    try {
      (void)store.load(key);
      FAIL() << "expected an error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(store.occupancy_path(key).filename().string()), std::string::npos)
          << e.what();
    }
  };
  fs::resize_file(file, size / 2);  // truncated
  expect_error_naming_file({0, 0});
  std::ofstream(store.occupancy_path({1, 0})) << "this is not a png";  // garbage
  expect_error_naming_file({1, 0});
  io::write_gray_png(store.occupancy_path({2, 0}),
                     io::GrayImage{100, 300, std::vector<std::uint8_t>(30000, 0)});
  expect_error_naming_file({2, 0});  // wrong size
}

TEST(TileStore, InterruptedWriteLeavesThePreviousTileReadable) {
  testing::TempDir dir("atomic");
  TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  const Tile original = patterned_tile({0, 0}, 300);
  store.save(original);
  const fs::path file = store.occupancy_path({0, 0});
  // A writer that dies midway: half the bytes of a new tile are written, then it throws.
  Tile changed = original;
  std::fill(changed.occupancy.begin(), changed.occupancy.end(), std::uint8_t{100});
  io::GrayImage img{300, 300, std::vector<std::uint8_t>(90000, 0)};
  const auto bytes = io::encode_gray_png(img);
  EXPECT_THROW(io::write_file_atomically(file,
                                         [&](std::FILE* f) {
                                           std::fwrite(bytes.data(), 1, bytes.size() / 2, f);
                                           throw std::runtime_error("power cut");
                                         }),
               std::runtime_error);
  const auto back = store.load({0, 0});
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->occupancy, original.occupancy);
  // No temp file is left behind, and a stale one from a crash does not confuse listing or loading.
  for (const auto& e : fs::directory_iterator(file.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  std::ofstream(file.parent_path() / ".tile_0_0.png.tmp.1.0") << "partial";
  EXPECT_EQ(store.list(), (std::vector<TileKey>{{0, 0}}));
}

}  // namespace
}  // namespace perennial::map
