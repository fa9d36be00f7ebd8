// Tile file names (tile_<ix>_<iy>.png, tile_<ix>_<iy>.g<N>.png), which must round-trip exactly, and the
// generation files a map folder holds (HEAD, generations/<N>.yaml). The first byte picks the parser.
#include <string>

#include "fuzz_common.hpp"
#include "perennial/map/map_generations.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::map;
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  if (data[0] % 2 == 0) {
    if (const auto k = parse_plain_tile_name(text)) {
      if (plain_tile_name(*k) != text) __builtin_trap();  // a parsed name must round-trip
    }
    if (const auto g = parse_generation_tile_name(text)) {
      if (generation_tile_name(g->first, g->second) != text) __builtin_trap();
    }
    return 0;
  }
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("perennial_fuzz_map_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d / "generations");
    return d;
  }();
  std::ofstream(dir / "HEAD", std::ios::binary | std::ios::trunc) << text;
  std::ofstream(generation_manifest_path(dir, 1), std::ios::binary | std::ios::trunc) << text;
  FUZZ_EXPECTED_ERRORS((void)read_head(dir));
  FUZZ_EXPECTED_ERRORS((void)read_generation(dir, 1));
  return 0;
}
