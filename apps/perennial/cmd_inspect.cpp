// perennial inspect PATH: what a recording holds (like `rosbag info` / `ros2 bag info`): format, duration,
// topics with types, counts and rates, and which streams perennial would use.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "command_registry.hpp"
#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/drive_recording.hpp"
#include "perennial/sensor/recording/message_log.hpp"
#include "recording_options.hpp"

namespace perennial::cli {
namespace {

struct InspectArgs {
  std::string path;
  RecordingArgs recording;
};

void run(const InspectArgs& a) {
  namespace rec = sensor::recording;
  const std::filesystem::path path(a.path);
  if (!rec::is_message_recording(path))
    throw InputError(
        fmt::format("{}: not a recording inspect reads (.bag, .db3, .mcap or a rosbag2 folder with "
                    "metadata.yaml)",
                    a.path));
  const auto log = rec::open_message_log(path);
  const auto& topics = log->topics();
  double first = 0.0, last = 0.0;
  std::size_t messages = 0;
  bool any = false;
  for (const auto& t : topics) {
    messages += t.count;
    if (t.count == 0) continue;
    first = any ? std::min(first, t.first_stamp) : t.first_stamp;
    last = any ? std::max(last, t.last_stamp) : t.last_stamp;
    any = true;
  }
  std::uintmax_t bytes = 0;
  std::error_code ec;
  if (std::filesystem::is_directory(path)) {
    for (const auto& e : std::filesystem::recursive_directory_iterator(path, ec))
      if (e.is_regular_file()) bytes += e.file_size();
  } else {
    bytes = std::filesystem::file_size(path, ec);
  }
  fmt::print("path:      {}\n", a.path);
  fmt::print("format:    {}\n", log->format());
  fmt::print("size:      {:.1f} MB\n", static_cast<double>(bytes) / 1e6);
  fmt::print("duration:  {:.3f} s\n", last - first);
  if (any) fmt::print("start:     {:.6f}\nend:       {:.6f}\n", first, last);
  fmt::print("messages:  {}\n", messages);
  fmt::print("topics:\n");
  std::size_t width = 0;
  for (const auto& t : topics) width = std::max(width, t.name.size());
  for (const auto& t : topics) {
    const double span = t.last_stamp - t.first_stamp;
    const std::string rate = t.count > 1 && span > 0
                                 ? fmt::format("{:8.2f} Hz", static_cast<double>(t.count - 1) / span)
                                 : fmt::format("{:>11}", "");
    fmt::print("  {:<{}}  {:>8} msgs  {}  {} ({})\n", t.name, width, t.count, rate, t.type,
               t.serialization == rec::Serialization::kCdr ? "cdr" : "ros1");
  }
  fmt::print("perennial would use:\n");
  try {
    const rec::StreamChoice c = rec::select_streams(topics, a.recording.resolved(), a.path);
    const auto line = [](const char* what, const std::string& topic) {
      fmt::print("  {:<10} {}\n", what, topic.empty() ? "-" : topic);
    };
    line("lidar", c.lidar.empty() ? "" : c.lidar + " (" + c.lidar_type + ")");
    line("odometry", c.odometry);
    line("imu", c.imu.empty() ? "" : c.imu);
    line("gnss", c.gnss);
    line("truth", c.truth);
    line("tf_static", c.tf_static);
    if (c.lidar.empty()) fmt::print("  (no LiDAR: groundtruth only; localize and build-map need one)\n");
  } catch (const InputError& e) {
    fmt::print("  not a drive perennial can run: {}\n", e.what());
  }
}

const RegisterCommand kRegisterInspect([](CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  auto* cmd = app.add_subcommand("inspect",
                                 "What a recording holds (ROS 1 bag, rosbag2, MCAP): topics, counts, "
                                 "rates, and the streams perennial would use");
  cmd->add_option("path", args->path, "A .bag, .db3, .mcap file or a rosbag2 folder")->required();
  add_topic_options(cmd, args->recording);
  cmd->callback([args] { run(*args); });
});

}  // namespace
}  // namespace perennial::cli
