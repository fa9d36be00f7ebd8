// open_message_log(): which reader a path needs, from what the path is (a rosbag2 folder, or a file by its
// extension), checked against the file's first bytes so that a renamed file gets a clear message.
#include "perennial/sensor/recording/message_log.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <string_view>

#include "perennial/core/error.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/ros1_bag.hpp"
#include "perennial/sensor/recording/rosbag2_sqlite.hpp"

namespace perennial::sensor::recording {
namespace {

constexpr std::string_view kAccepted = "(.bag, .db3, .mcap or a rosbag2 folder with metadata.yaml)";

enum class Content { kRos1Bag, kSqlite, kMcap, kEmpty, kOther };

Content sniff(const std::filesystem::path& file) {
  std::array<char, 16> head{};
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open", file.string()));
  in.read(head.data(), head.size());
  const std::string_view h(head.data(), static_cast<std::size_t>(in.gcount()));
  if (h.empty()) return Content::kEmpty;
  if (h.starts_with("#ROSBAG V")) return Content::kRos1Bag;
  if (h == std::string_view("SQLite format 3\0", 16)) return Content::kSqlite;
  if (h.starts_with("\x89MCAP0\r\n")) return Content::kMcap;
  return Content::kOther;
}

std::string_view describe(Content c) {
  switch (c) {
    case Content::kRos1Bag:
      return "a ROS 1 bag (.bag)";
    case Content::kSqlite:
      return "an sqlite3 database (.db3)";
    case Content::kMcap:
      return "an MCAP file (.mcap)";
    case Content::kEmpty:
      return "empty";
    default:
      return "something else";
  }
}

}  // namespace

std::unique_ptr<MessageLog> open_message_log(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw InputError(fmt::format("{}: no such file or folder", path.string()));
  if (fs::is_directory(status)) {
    if (!fs::is_regular_file(path / "metadata.yaml"))
      throw InputError(fmt::format("{}: a folder without metadata.yaml: not a recording perennial reads {}",
                                   path.string(), kAccepted));
    return open_rosbag2_sqlite(path);  // reads the storage from metadata.yaml: sqlite3 or mcap
  }
  if (path.filename() == "metadata.yaml")
    return open_rosbag2_sqlite(path.parent_path().empty() ? "." : path.parent_path());
  if (!fs::is_regular_file(status))
    throw InputError(
        fmt::format("{}: not a regular file: not a recording perennial reads {}", path.string(), kAccepted));

  const std::string ext = path.extension().string();
  const Content expected = ext == ".bag"    ? Content::kRos1Bag
                           : ext == ".db3"  ? Content::kSqlite
                           : ext == ".mcap" ? Content::kMcap
                                            : Content::kOther;
  const Content found = sniff(path);
  if (expected == Content::kOther)
    throw InputError(fmt::format(
        "{}: not a recording perennial reads {}{}", path.string(), kAccepted,
        found == Content::kOther ? std::string() : fmt::format("; its content is {}", describe(found))));
  if (found == Content::kEmpty) throw InputError(fmt::format("{}: empty file", path.string()));
  if (found != expected)
    throw InputError(fmt::format("{}: named {} but {}", path.string(), ext,
                                 found == Content::kOther
                                     ? fmt::format("its first bytes are not those of {}", describe(expected))
                                     : fmt::format("its content is {}", describe(found))));
  switch (expected) {
    case Content::kRos1Bag:
      return open_ros1_bag(path);
    case Content::kSqlite:
      return open_rosbag2_sqlite(path);
    default:
      return open_mcap(path);
  }
}

}  // namespace perennial::sensor::recording
