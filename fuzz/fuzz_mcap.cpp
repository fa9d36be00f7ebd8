// MCAP recordings: header, summary or a linear scan, chunks (lz4, zstd), messages of every topic.
#include "fuzz_common.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/message_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  using namespace perennial::sensor::recording;
  const auto file = fuzz::input_file(data, size, ".mcap");
  FUZZ_EXPECTED_ERRORS({
    const auto log = open_mcap(file);
    log->read({}, [](const Message& m) { (void)m.data.size(); });
  });
  return 0;
}
