// dataset.yaml, a day's manifest (in its own folder).
#include "fuzz_common.hpp"
#include "perennial/sensor/dataset/day_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = [] {
    const auto d =
        std::filesystem::temp_directory_path() / ("perennial_fuzz_day_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  std::ofstream(dir / "dataset.yaml", std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  FUZZ_EXPECTED_ERRORS((void)perennial::sensor::load_day_dataset(dir));
  return 0;
}
