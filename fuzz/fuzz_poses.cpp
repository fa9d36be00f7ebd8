// Trajectory files: TUM (t x y z qx qy qz qw), "t x y theta" poses and the benchmark's relations
// (t1 t2 x y z roll pitch yaw).
#include <sstream>
#include <string>

#include "fuzz_common.hpp"
#include "perennial/evaluation/relations.hpp"
#include "perennial/evaluation/tum.hpp"
#include "perennial/evaluation/xyt_poses.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream a(text), b(text), c(text);
  FUZZ_EXPECTED_ERRORS((void)perennial::evaluation::read_tum(a, "fuzz.tum"));
  FUZZ_EXPECTED_ERRORS((void)perennial::evaluation::read_xyt_poses(b, "fuzz.txt"));
  FUZZ_EXPECTED_ERRORS((void)perennial::evaluation::read_relations(c, "fuzz.relations"));
  return 0;
}
