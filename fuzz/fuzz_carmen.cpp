// CARMEN logs (FLASER, ROBOTLASER1, ODOM, PARAM) from a stream, and through a .gz or .bz2 file.
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "perennial/mapping/carmen_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::mapping;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  FUZZ_EXPECTED_ERRORS((void)read_carmen_log(in, "fuzz.clf", {}, false));
  if (size > 2 && data[0] == 0x1f && data[1] == 0x8b) {  // gzip: the bounded, streamed decompression
    const auto file = fuzz::input_file(data, size, ".clf.gz");
    FUZZ_EXPECTED_ERRORS((void)read_carmen_log(file, {}, false));
  }
  if (size > 3 && data[0] == 'B' && data[1] == 'Z' && data[2] == 'h') {  // bzip2, through libbz2
    const auto file = fuzz::input_file(data, size, ".clf.bz2");
    FUZZ_EXPECTED_ERRORS((void)read_carmen_log(file, {}, false));
  }
  return 0;
}
