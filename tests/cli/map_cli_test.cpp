#include <gtest/gtest.h>

#include "../map/test_map_dir.hpp"
#include "perennial/io/png_image.hpp"
#include "perennial/map/tile_store.hpp"
#include "run_cli.hpp"

namespace perennial {
namespace {

map::TileStore two_tile_map(const std::filesystem::path& dir) {
  map::TileStore store = map::TileStore::create(dir, map::MapMetadata{});
  map::Tile a = map::Tile::unknown({-1, 0}, 300);
  std::fill(a.occupancy.begin(), a.occupancy.begin() + 300 * 150, std::uint8_t{0});
  a.occupancy[a.index({10, 10})] = 100;
  a.ensure_mask();
  a.fixed[a.index({10, 10})] = 1;
  store.save(a);
  store.save(map::Tile::unknown({0, 0}, 300));
  return store;
}

TEST(MapCli, InfoPrintsTilesExtentAndMemory) {
  testing::TempDir dir("cli_info");
  two_tile_map(dir.path);
  const auto r = testing::run_cli("map info " + dir.path.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 occupancy, 1 mask"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("x [-30.0, 30.0] m, y [0.0, 30.0] m"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1 fixed"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("MB in memory"), std::string::npos) << r.output;
}

TEST(MapCli, ExportWritesAMosaicOfTheWholeMapOrARegion) {
  testing::TempDir dir("cli_export");
  two_tile_map(dir.path);
  const auto png = dir.path / "mosaic.png";
  auto r = testing::run_cli("map export " + dir.path.string() + " --png " + png.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  io::GrayImage img = io::read_gray_png(png);
  EXPECT_EQ(img.width, 600);
  EXPECT_EQ(img.height, 300);
  EXPECT_EQ(img.pixels[299 * 600 + 0], 255);   // south-west corner: free, white
  EXPECT_EQ(img.pixels[0], 127);               // north-west: unknown grey
  EXPECT_EQ(img.pixels[(299 - 10) * 600 + 10], 0);  // the occupied cell, black
  r = testing::run_cli("map export " + dir.path.string() + " --png " + png.string() + " --region -5,0,5,2 --mask");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  img = io::read_gray_png(png);
  EXPECT_EQ(img.width, 100);
  EXPECT_EQ(img.height, 20);
}

TEST(MapCli, CorruptTileGivesOneLineNamingTheFileAndNonZeroExit) {
  testing::TempDir dir("cli_corrupt");
  const map::TileStore store = two_tile_map(dir.path);
  std::filesystem::resize_file(store.occupancy_path({0, 0}), 40);
  const auto r = testing::run_cli("map info " + dir.path.string());
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("tile_0_0.png"), std::string::npos) << r.output;
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
  const auto missing = testing::run_cli("map info " + (dir.path / "nope").string());
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("no such map folder"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace perennial
