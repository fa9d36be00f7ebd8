// Seed maker for fuzz_ros_messages (not a fuzz target): writes the first messages of each topic of a
// recording as <out>/<topic>_<n>, prefixed with the target's selector byte (type, serialization).
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "perennial/sensor/recording/message_log.hpp"

int main(int argc, char** argv) {
  using namespace perennial::sensor::recording;
  if (argc != 4) {
    std::fprintf(stderr, "usage: extract_messages RECORDING OUT_DIR MAX_BYTES\n");
    return 2;
  }
  const std::filesystem::path out = argv[2];
  const std::size_t max_bytes = std::stoul(argv[3]);
  std::filesystem::create_directories(out);
  const std::map<std::string, int> kinds = {{"sensor_msgs/PointCloud2", 0}, {"velodyne_msgs/VelodyneScan", 1},
                                            {"nav_msgs/Odometry", 2},       {"sensor_msgs/Imu", 3},
                                            {"sensor_msgs/NavSatFix", 4},   {"tf2_msgs/TFMessage", 5}};
  std::map<std::string, int> written;
  const auto log = open_message_log(argv[1]);
  log->read({}, [&](const Message& m) {
    const auto kind = kinds.find(m.topic->type);
    if (kind == kinds.end() || m.data.size() + 1 > max_bytes || written[m.topic->name] >= 2) return;
    std::string name = m.topic->name;
    std::string prefix = log->format().substr(0, 4);
    for (std::string* t : {&name, &prefix})
      for (char& c : *t) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
    const char selector =
        static_cast<char>(kind->second << 1 | (m.topic->serialization == Serialization::kCdr));
    std::ofstream f(out / (prefix + name + "_" + std::to_string(written[m.topic->name]++)), std::ios::binary);
    f.put(selector).write(reinterpret_cast<const char*>(m.data.data()),
                          static_cast<std::streamsize>(m.data.size()));
  });
  return 0;
}
