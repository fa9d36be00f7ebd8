// PNG tiles and masks: io::decode_gray_png at the tile size bound and the default one.
#include "fuzz_common.hpp"
#include "perennial/io/png_image.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FUZZ_EXPECTED_ERRORS((void)perennial::io::decode_gray_png({data, size}, "fuzz.png", 300));
  FUZZ_EXPECTED_ERRORS((void)perennial::io::decode_gray_png({data, size}, "fuzz.png", 2048));
  return 0;
}
