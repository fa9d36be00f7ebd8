// Trajectory files: TUM (t x y z qx qy qz qw) and "t x y theta" poses.
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "perennial/evaluation/tum.hpp"
#include "perennial/evaluation/xyt_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream a(text), b(text);
  FUZZ_EXPECTED_ERRORS((void)perennial::evaluation::read_tum(a, "fuzz.tum"));
  FUZZ_EXPECTED_ERRORS((void)perennial::evaluation::read_xyt_poses(b, "fuzz.txt"));
  return 0;
}
