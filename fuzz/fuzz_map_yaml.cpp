// map.yaml, the map manifest.
#include "fuzz_common.hpp"
#include "perennial/map/map_metadata.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::input_file(data, size, "_map.yaml");
  FUZZ_EXPECTED_ERRORS((void)perennial::map::read_map_metadata(file));
  return 0;
}
