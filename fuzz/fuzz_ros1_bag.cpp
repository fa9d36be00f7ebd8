// ROS 1 bags (format 2.0) through librosbag_storage: records, chunks (none, bz2, lz4), connections, indexes
// and the messages of every topic.
#include "fuzz_common.hpp"
#include "perennial/sensor/recording/message_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor::recording;
  const auto file = fuzz::input_file(data, size, ".bag");
  FUZZ_EXPECTED_ERRORS({
    const auto log = open_message_log(file);
    log->read({}, [](const Message& m) { (void)m.data.size(); });
  });
  return 0;
}
