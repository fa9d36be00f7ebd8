// A drive that does not belong to the map is refused before anything is written (issue 17): a map without
// tiles, a recording whose georeference is not the map's, a GPS path that crosses no tile.
#include <gtest/gtest.h>

#include <string>

#include "../map/test_map_dir.hpp"
#include "perennial/core/error.hpp"
#include "perennial/localization/drive.hpp"
#include "perennial/map/tile_store.hpp"

namespace perennial::localization {
namespace {

const GeoPoint kOrigin{47.2484, -1.5504, 30.0};

// The error check_drive_belongs_to_map() throws, or "" when it accepts the drive.
std::string refusal(const std::optional<GeoPoint>& origin, std::optional<bool> crosses,
                    const map::TileStore& store) {
  try {
    check_drive_belongs_to_map("day-07", origin, crosses, store);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DriveBelongsToMap, AnEmptyMapAFarOriginAndAPathOffTheTilesAreRefused) {
  testing::TempDir dir("belongs");
  map::TileStore store = map::TileStore::create(dir.path / "map", {Georeference(kOrigin), {}});
  EXPECT_NE(refusal(kOrigin, true, store).find("the map has no tile"), std::string::npos);

  store.save(map::Tile::unknown({0, 0}, store.grid().cells_per_side()));
  EXPECT_EQ(refusal(kOrigin, true, store), "");
  EXPECT_EQ(refusal(kOrigin, std::nullopt, store), "");  // no filter path: the georeference decides
  // 0.0001 deg of latitude is 11 m: the updates would be written 11 m off.
  const std::string far =
      refusal(GeoPoint{kOrigin.latitude_deg + 1e-4, kOrigin.longitude_deg, 30.0}, true, store);
  EXPECT_NE(far.find("day-07"), std::string::npos) << far;
  EXPECT_NE(far.find("m from the map's origin"), std::string::npos) << far;
  const std::string off = refusal(kOrigin, false, store);
  EXPECT_NE(off.find("does not cross any of the 1 tiles"), std::string::npos) << off;
}

}  // namespace
}  // namespace perennial::localization
