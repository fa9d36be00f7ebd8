#include "perennial/map/fixed_mask.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>

#include "../cli/run_cli.hpp"
#include "perennial/core/error.hpp"
#include "test_map_dir.hpp"

namespace perennial::map {
namespace {

/// Writes a GeoJSON whose shapes are given in the map frame (converted to lon/lat with the map's origin).
std::string lonlat(const Georeference& g, double x, double y) {
  const GeoPoint p = g.to_geographic({x, y, 0.0});
  return fmt::format("[{:.10f}, {:.10f}]", p.longitude_deg, p.latitude_deg);
}

std::filesystem::path write_geojson(const std::filesystem::path& dir, const Georeference& g) {
  const auto file = dir / "fixed.geojson";
  std::ofstream(file) << "{\"type\": \"FeatureCollection\", \"features\": [\n"
                      << "{\"type\": \"Feature\", \"properties\": {\"kind\": \"building\"}, \"geometry\": "
                      << "{\"type\": \"Polygon\", \"coordinates\": [[" << lonlat(g, 1.0, 1.0) << ", "
                      << lonlat(g, 3.0, 1.0) << ", " << lonlat(g, 3.0, 3.0) << ", " << lonlat(g, 1.0, 3.0)
                      << ", " << lonlat(g, 1.0, 1.0) << "]]}},\n"
                      << "{\"type\": \"Feature\", \"properties\": {\"kind\": \"trunk\", \"radius_m\": 0.25}, "
                      << "\"geometry\": {\"type\": \"Point\", \"coordinates\": " << lonlat(g, -5.0, -5.0)
                      << "}},\n"
                      << "{\"type\": \"Feature\", \"properties\": {\"width_m\": 0.2}, \"geometry\": "
                      << "{\"type\": \"LineString\", \"coordinates\": [" << lonlat(g, -10.0, 10.05) << ", "
                      << lonlat(g, -8.0, 10.05) << "]}}\n]}\n";
  return file;
}

TEST(FixedMask, RasterisesPolygonsDiscsAndBandsFromGeoJson) {
  testing::TempDir dir("mask");
  const TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  const auto shapes = read_mask_geojson(write_geojson(dir.path, store.metadata().georeference),
                                        store.metadata().georeference);
  ASSERT_EQ(shapes.size(), 3u);
  const MaskRasterStats s = rasterize_mask(store, shapes);
  EXPECT_EQ(s.tiles, 3u);  // (0,0) for the building, (-1,-1) for the trunk, (-1,0) for the band
  const auto count_fixed = [&](TileKey k) {
    const auto t = store.load(k);
    return t ? std::count(t->fixed.begin(), t->fixed.end(), 1) : 0;
  };
  EXPECT_EQ(count_fixed({0, 0}), 400);  // 2 m x 2 m of 0.1 m cells (the ~1e-6 m lon/lat round trip aside)
  EXPECT_NEAR(static_cast<double>(count_fixed({-1, -1})), M_PI * 2.5 * 2.5, 6.0);
  // 2 m long, 0.2 m wide: two rows of twenty cells, plus what the round caps reach beyond the ends.
  EXPECT_GE(count_fixed({-1, 0}), 40);
  EXPECT_LE(count_fixed({-1, 0}), 44);
}

TEST(FixedMask, KeepsOccupancyAndReportsBadFiles) {
  testing::TempDir dir("mask_bad");
  TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  Tile t = Tile::unknown({0, 0}, 300);
  t.occupancy[0] = 99;
  store.save(t);
  rasterize_mask(store, read_mask_geojson(write_geojson(dir.path, store.metadata().georeference),
                                          store.metadata().georeference));
  EXPECT_EQ(store.load({0, 0})->occupancy[0], 99);
  std::ofstream(dir.path / "bad.geojson") << "{\"type\": \"Feature\", \"geometry\": {\"type\": \"Polygon\", "
                                             "\"coordinates\": [[[1, 2], [3]]]}}";
  try {
    read_mask_geojson(dir.path / "bad.geojson", store.metadata().georeference);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.geojson"), std::string::npos) << e.what();
  }
}

TEST(FixedMask, CliWritesMaskTiles) {
  testing::TempDir dir("mask_cli");
  const TileStore store = TileStore::create(dir.path / "map", MapMetadata{});
  const auto file = write_geojson(dir.path, store.metadata().georeference);
  const auto r =
      perennial::testing::run_cli("mask from-geojson " + (dir.path / "map").string() + " " + file.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("3 shapes"), std::string::npos) << r.output;
  EXPECT_TRUE(std::filesystem::exists(store.mask_path({0, 0})));
  EXPECT_FALSE(std::filesystem::exists(store.occupancy_path({0, 0})));  // a mask alone, no occupancy invented
}

// Found by fuzzing (fuzz_geojson): a Feature without "geometry" (here misspelt "geoidmetry"), a document
// without it and a GeometryCollection without "geometries" read a missing member of a const json, an
// assertion in nlohmann::json. Each is now an InputError naming the file and the feature.
TEST(FixedMask, MissingGeometryMembersAreInputErrors) {
  testing::TempDir dir("mask_missing");
  const Georeference geo;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"radius_m": 0.3},
           "geoidmetry": {"type": "Point", "coordinates": [0, 0]}}]})",
       "feature 0: no geometry type"},
      {R"({"type": "Feature", "properties": {}})", "feature 0: no geometry type"},
      {R"({"type": "GeometryCollection"})", ""},
      {R"({"type": "FeatureCollection", "features": [3]})", "feature 0: malformed GeoJSON"},
  };
  for (const auto& [text, needle] : cases) {
    std::ofstream(dir.path / "f.geojson") << text;
    if (needle.empty()) {  // an empty collection: no shape
      EXPECT_TRUE(read_mask_geojson(dir.path / "f.geojson", geo).empty()) << text;
      continue;
    }
    try {
      (void)read_mask_geojson(dir.path / "f.geojson", geo);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("f.geojson: " + needle), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace perennial::map
