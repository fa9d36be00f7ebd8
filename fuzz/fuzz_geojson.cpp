// GeoJSON masks of fixed structures (polygons, discs, bands).
#include "fuzz_common.hpp"
#include "perennial/map/fixed_mask.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const perennial::Georeference geo;
  const auto file = fuzz::input_file(data, size, ".geojson");
  FUZZ_EXPECTED_ERRORS((void)perennial::map::read_mask_geojson(file, geo));
  return 0;
}
