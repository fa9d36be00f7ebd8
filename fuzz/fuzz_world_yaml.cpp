// The simulator's world file (docs/world-format.md): origin, route, buildings, parking rows, objects.
#include "fuzz_common.hpp"
#include "perennial/simulation/world_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::input_file(data, size, "_world.yaml");
  FUZZ_EXPECTED_ERRORS((void)perennial::simulation::read_world_yaml(file));
  return 0;
}
