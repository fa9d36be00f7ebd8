// rosbag2 sqlite3 databases (.db3): the tables, topics and messages.
#include "fuzz_common.hpp"
#include "perennial/sensor/recording/message_log.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace perennial::sensor;
  using namespace perennial::sensor::recording;
  const auto file = fuzz::input_file(data, size, ".db3");
  FUZZ_EXPECTED_ERRORS({
    const auto log = open_message_log(file);
    log->read({}, [](const Message& m) { (void)m.data.size(); });
  });
  return 0;
}
