// rosbag2 bags: the sqlite3 storage (a `.db3` file: tables `topics` and `messages`) and the bag folder
// (`metadata.yaml` listing the storage and its files, sqlite3 or MCAP). Databases are opened read-only and
// immutable, so that sqlite never writes a journal or lock beside a bag on a read-only share.
#include "perennial/sensor/recording/rosbag2_sqlite.hpp"

#include <fmt/format.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>
#include <zstd.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <map>
#include <unordered_map>

#include "perennial/core/error.hpp"
#include "perennial/io/regular_file.hpp"
#include "perennial/sensor/recording/mcap.hpp"
#include "perennial/sensor/recording/message_schemas.hpp"

namespace perennial::sensor::recording {
namespace {

constexpr std::uint64_t kMaxMessage = 1ull << 32;  // bound on a zstd-compressed message's declared size

double seconds(std::int64_t ns) {
  const std::int64_t s = ns >= 0 ? ns / 1'000'000'000 : (ns - 999'999'999) / 1'000'000'000;  // floor
  return static_cast<double>(s) + 1e-9 * static_cast<double>(ns - s * 1'000'000'000);
}

// "file:" URI of a path; %, ? and # would otherwise end or escape the path.
std::string sqlite_uri(const std::filesystem::path& path) {
  std::string uri = "file:";
  for (const char c : std::filesystem::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#')
      uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
    else
      uri += c;
  }
  return uri + "?immutable=1";
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql, std::string_view file) : db_(db), file_(file) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK)
      throw InputError(fmt::format("{}: not a rosbag2 database: {}", file, sqlite3_errmsg(db)));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  /// Next row; false at the end.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw InputError(fmt::format("{}: sqlite: {}", file_, sqlite3_errmsg(db_)));
  }
  [[nodiscard]] std::int64_t integer(int column) const { return sqlite3_column_int64(stmt_, column); }
  [[nodiscard]] std::string text(int column) const {
    const auto* s = sqlite3_column_text(stmt_, column);
    return s == nullptr ? std::string() : std::string(reinterpret_cast<const char*>(s));
  }
  [[nodiscard]] std::span<const std::uint8_t> blob(int column) const {
    const void* p = sqlite3_column_blob(stmt_, column);  // before column_bytes, as sqlite asks
    const int n = sqlite3_column_bytes(stmt_, column);
    return {static_cast<const std::uint8_t*>(p), p == nullptr ? 0 : static_cast<std::size_t>(n)};
  }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
  std::string_view file_;  ///< for messages; the log outlives its statements
};

class Rosbag2SqliteLog final : public MessageLog {
 public:
  Rosbag2SqliteLog(const std::filesystem::path& file, bool zstd_messages)
      : path_(file), name_(file.string()), zstd_messages_(zstd_messages) {
    check_magic();
    const int rc =
        sqlite3_open_v2(sqlite_uri(file).c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr);
    if (rc != SQLITE_OK) {
      const std::string why = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
      sqlite3_close(db_);
      throw InputError(fmt::format("{}: cannot open the database: {}", name_, why));
    }
    try {
      load_topics();
    } catch (...) {
      sqlite3_close(db_);
      throw;
    }
  }
  ~Rosbag2SqliteLog() override { sqlite3_close(db_); }
  Rosbag2SqliteLog(const Rosbag2SqliteLog&) = delete;
  Rosbag2SqliteLog& operator=(const Rosbag2SqliteLog&) = delete;

  [[nodiscard]] std::string format() const override { return "rosbag2 sqlite3"; }
  [[nodiscard]] const std::filesystem::path& path() const override { return path_; }
  [[nodiscard]] const std::vector<TopicInfo>& topics() const override { return topics_; }

  void read(const std::vector<std::string>& topics,
            const std::function<void(const Message&)>& on_message) const override {
    std::string where;  // topic ids come from the database itself: integers, safe to inline
    for (const auto& [id, index] : topic_of_id_) {
      if (!topics.empty() && std::find(topics.begin(), topics.end(), topics_[index].name) == topics.end())
        continue;
      where += where.empty() ? fmt::format("{}", id) : fmt::format(",{}", id);
    }
    if (where.empty()) return;
    // The timestamp index holds (timestamp, rowid): this order needs no sort.
    Statement rows(
        db_,
        fmt::format("SELECT topic_id, timestamp, data FROM messages{} ORDER BY timestamp, id",
                    topics.empty() ? std::string() : fmt::format(" WHERE topic_id IN ({})", where)),
        name_);
    std::vector<std::uint8_t> inflated;
    while (rows.step()) {
      const auto topic = topic_of_id_.find(rows.integer(0));
      if (topic == topic_of_id_.end())  // only a corrupt database: the counts found them all
        throw InputError(fmt::format("{}: a message on topic id {}, which the topics table lacks", name_,
                                     rows.integer(0)));
      Message m;
      m.topic = &topics_[topic->second];
      m.stamp = seconds(rows.integer(1));
      m.data = rows.blob(2);
      if (zstd_messages_) m.data = inflate(m.data, inflated, rows.integer(1));
      on_message(m);
    }
  }

 private:
  void check_magic() const {
    std::array<char, 16> head{};
    io::require_regular_file(path_, "rosbag2 database");
    std::ifstream in(path_, std::ios::binary);
    if (!in) throw InputError(fmt::format("{}: cannot open", name_));
    in.read(head.data(), head.size());
    if (in.gcount() != 16 || std::string_view(head.data(), 16) != std::string_view("SQLite format 3\0", 16))
      throw InputError(fmt::format("{}: not an sqlite3 database (no SQLite header)", name_));
  }

  // Topics by name (rosbag2 may list a topic once per QoS change), with their counts and time span.
  void load_topics() {
    std::map<std::string, TopicInfo> by_name;
    std::unordered_map<std::int64_t, std::string> name_of_id;
    Statement t(db_, "SELECT id, name, type, serialization_format FROM topics", name_);
    while (t.step()) {
      TopicInfo topic;
      topic.name = t.text(1);
      topic.type = ros1_type_name(t.text(2));
      const std::string format = t.text(3);
      topic.serialization = format == "ros1" ? Serialization::kRos1 : Serialization::kCdr;
      const auto [it, added] = by_name.try_emplace(topic.name, topic);
      if (!added && (it->second.type != topic.type || it->second.serialization != topic.serialization))
        throw InputError(fmt::format("{}: topic {} is listed with two types ({}, {})", name_, topic.name,
                                     it->second.type, topic.type));
      name_of_id[t.integer(0)] = topic.name;
    }
    Statement c(db_,
                "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id",
                name_);
    while (c.step()) {
      const auto name = name_of_id.find(c.integer(0));
      if (name == name_of_id.end())
        throw InputError(
            fmt::format("{}: messages on topic id {}, which the topics table lacks", name_, c.integer(0)));
      TopicInfo& topic = by_name.at(name->second);
      const double first = seconds(c.integer(2));
      const double last = seconds(c.integer(3));
      topic.first_stamp = topic.count == 0 ? first : std::min(topic.first_stamp, first);
      topic.last_stamp = topic.count == 0 ? last : std::max(topic.last_stamp, last);
      topic.count += static_cast<std::size_t>(c.integer(1));
    }
    for (auto& [name, topic] : by_name) topics_.push_back(std::move(topic));
    for (const auto& [id, name] : name_of_id) {
      const auto it = std::lower_bound(topics_.begin(), topics_.end(), name,
                                       [](const TopicInfo& a, const std::string& n) { return a.name < n; });
      topic_of_id_[id] = static_cast<std::size_t>(it - topics_.begin());
    }
  }

  // A message of a bag recorded with `--compression-mode message`: one zstd frame per message.
  std::span<const std::uint8_t> inflate(std::span<const std::uint8_t> in, std::vector<std::uint8_t>& out,
                                        std::int64_t stamp) const {
    const unsigned long long size = ZSTD_getFrameContentSize(in.data(), in.size());
    if (size == ZSTD_CONTENTSIZE_ERROR || size == ZSTD_CONTENTSIZE_UNKNOWN || size > kMaxMessage)
      throw InputError(fmt::format("{}: message at {} ns: not a zstd frame of known size", name_, stamp));
    out.resize(static_cast<std::size_t>(size));
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in.data(), in.size());
    if (ZSTD_isError(n) || n != size)
      throw InputError(fmt::format("{}: message at {} ns: zstd: {}", name_, stamp,
                                   ZSTD_isError(n) ? ZSTD_getErrorName(n) : "short frame"));
    return out;
  }

  std::filesystem::path path_;
  std::string name_;
  bool zstd_messages_;
  sqlite3* db_ = nullptr;
  std::vector<TopicInfo> topics_;
  std::map<std::int64_t, std::size_t> topic_of_id_;  ///< topics.id -> index in topics_
};

// The files of a split bag, read one after the other (rosbag2 splits by time, so they follow each other),
// as one log whose topics merge those of the files.
class SplitLog final : public MessageLog {
 public:
  SplitLog(const std::filesystem::path& folder, std::vector<std::unique_ptr<MessageLog>> parts)
      : path_(folder), parts_(std::move(parts)) {
    std::map<std::string, TopicInfo> by_name;
    for (const auto& part : parts_) {
      for (const TopicInfo& t : part->topics()) {
        const auto [it, added] = by_name.try_emplace(t.name, t);
        if (added) continue;
        TopicInfo& m = it->second;
        if (t.count == 0) continue;
        m.first_stamp = m.count == 0 ? t.first_stamp : std::min(m.first_stamp, t.first_stamp);
        m.last_stamp = m.count == 0 ? t.last_stamp : std::max(m.last_stamp, t.last_stamp);
        m.count += t.count;
      }
    }
    for (auto& [name, t] : by_name) topics_.push_back(std::move(t));
    for (const auto& part : parts_) {
      for (const TopicInfo& t : part->topics()) {
        const auto it = std::lower_bound(topics_.begin(), topics_.end(), t.name,
                                         [](const TopicInfo& a, const std::string& n) { return a.name < n; });
        merged_[&t] = &*it;
      }
    }
  }

  [[nodiscard]] std::string format() const override { return parts_.front()->format(); }
  [[nodiscard]] const std::filesystem::path& path() const override { return path_; }
  [[nodiscard]] const std::vector<TopicInfo>& topics() const override { return topics_; }
  void read(const std::vector<std::string>& topics,
            const std::function<void(const Message&)>& on_message) const override {
    for (const auto& part : parts_) {
      part->read(topics, [&](const Message& m) {
        Message merged = m;
        merged.topic = merged_.at(m.topic);
        on_message(merged);
      });
    }
  }

 private:
  std::filesystem::path path_;
  std::vector<std::unique_ptr<MessageLog>> parts_;
  std::vector<TopicInfo> topics_;
  std::unordered_map<const TopicInfo*, const TopicInfo*> merged_;  ///< a part's topic -> ours
};

// A bag folder: metadata.yaml names the storage and the files, in order.
std::unique_ptr<MessageLog> open_bag_folder(const std::filesystem::path& folder) {
  const std::filesystem::path metadata = folder / "metadata.yaml";
  std::string storage, compression_format, compression_mode;
  std::vector<std::string> files;
  io::require_regular_file(metadata, "rosbag2 metadata");
  try {
    const YAML::Node info = YAML::LoadFile(metadata.string())["rosbag2_bagfile_information"];
    if (!info) throw InputError(fmt::format("{}: no rosbag2_bagfile_information", metadata.string()));
    storage = info["storage_identifier"].as<std::string>("");
    compression_format = info["compression_format"].as<std::string>("");
    compression_mode = info["compression_mode"].as<std::string>("");
    if (info["relative_file_paths"])
      for (const YAML::Node& f : info["relative_file_paths"]) files.push_back(f.as<std::string>());
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: {}", metadata.string(), e.what()));
  }
  if (files.empty()) throw InputError(fmt::format("{}: lists no relative_file_paths", metadata.string()));
  const bool zstd_messages = compression_mode == "MESSAGE" || compression_mode == "message";
  if (!compression_mode.empty() && compression_mode != "NONE" && !zstd_messages)
    throw InputError(fmt::format("{}: files compressed as a whole ({}, {}): run `ros2 bag decompress` first",
                                 metadata.string(), compression_format, compression_mode));
  if (zstd_messages && compression_format != "zstd")
    throw InputError(fmt::format("{}: messages compressed with '{}': only zstd is read", metadata.string(),
                                 compression_format));
  if (storage != "sqlite3" && storage != "mcap")
    throw InputError(
        fmt::format("{}: storage '{}': perennial reads sqlite3 and mcap bags", metadata.string(), storage));
  if (storage == "mcap" && zstd_messages)
    throw InputError(
        fmt::format("{}: per-message compression in an MCAP bag is not read", metadata.string()));

  std::vector<std::unique_ptr<MessageLog>> parts;
  for (const std::string& f : files) {
    std::filesystem::path file = folder / f;
    // Early rosbag2 releases wrote the paths with the bag folder's name in front.
    if (!std::filesystem::exists(file) &&
        std::filesystem::exists(folder / std::filesystem::path(f).filename()))
      file = folder / std::filesystem::path(f).filename();
    if (!std::filesystem::is_regular_file(file))
      throw InputError(fmt::format("{}: lists {}, which is not in the folder", metadata.string(), f));
    if (storage == "mcap")
      parts.push_back(open_mcap(file));
    else
      parts.push_back(std::make_unique<Rosbag2SqliteLog>(file, zstd_messages));
  }
  if (parts.size() == 1) return std::move(parts.front());
  return std::make_unique<SplitLog>(folder, std::move(parts));
}

}  // namespace

std::unique_ptr<MessageLog> open_rosbag2_sqlite(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) {
    if (!std::filesystem::is_regular_file(path / "metadata.yaml"))
      throw InputError(fmt::format("{}: a folder without metadata.yaml is not a rosbag2 bag", path.string()));
    return open_bag_folder(path);
  }
  return std::make_unique<Rosbag2SqliteLog>(path, false);
}

}  // namespace perennial::sensor::recording
