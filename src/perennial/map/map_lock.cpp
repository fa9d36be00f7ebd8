#include "perennial/map/map_lock.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <map>
#include <mutex>

namespace perennial::map {
namespace fs = std::filesystem;
namespace {

std::mutex& registry_mutex() {
  static std::mutex m;
  return m;
}
// Locks held by this process, by canonical map folder. A forked child inherits the table but not the
// ownership: entries are only reused by the process that took them (pid check).
std::map<std::string, std::weak_ptr<MapLock>>& registry() {
  static std::map<std::string, std::weak_ptr<MapLock>> r;
  return r;
}
std::map<std::string, int>& registry_pid() {
  static std::map<std::string, int> r;
  return r;
}

std::string key_of(const fs::path& dir) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(dir, ec);
  return (ec ? fs::absolute(dir) : c).string();
}

}  // namespace

bool MapLock::held_by_this_process(const fs::path& dir) {
  const std::lock_guard guard(registry_mutex());
  const std::string key = key_of(dir);
  const auto it = registry().find(key);
  return it != registry().end() && !it->second.expired() && registry_pid()[key] == ::getpid();
}

std::shared_ptr<MapLock> MapLock::acquire(const fs::path& dir, bool wait) {
  const std::lock_guard guard(registry_mutex());
  const std::string key = key_of(dir);
  const int pid = ::getpid();
  if (auto it = registry().find(key); it != registry().end() && registry_pid()[key] == pid)
    if (auto held = it->second.lock()) return held;
  const fs::path file = dir / ".lock";
  const int fd = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0)
    throw std::runtime_error(
        fmt::format("{}: cannot open the map's lock file: {}", file.string(), std::strerror(errno)));
  while (::flock(fd, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) {
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EWOULDBLOCK) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
      ::close(fd);
      const std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("?");
      throw MapLockedError(
          fmt::format("{}: another process (pid {}) is updating this map; wait for it or use --wait",
                      dir.string(), holder.substr(0, holder.find_first_of("\n "))));
    }
    ::close(fd);
    throw std::runtime_error(fmt::format("{}: cannot lock: {}", file.string(), std::strerror(err)));
  }
  const std::string text = fmt::format("{}\n", pid);
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t w = ::pwrite(fd, text.data(), text.size(), 0);
  }
  std::shared_ptr<MapLock> lock(new MapLock(key, fd, pid));
  registry()[key] = lock;
  registry_pid()[key] = pid;
  return lock;
}

MapLock::~MapLock() {
  if (fd_ >= 0) {
    if (pid_ == ::getpid()) {
      [[maybe_unused]] const int t = ::ftruncate(fd_, 0);
      ::flock(fd_, LOCK_UN);
    }
    ::close(fd_);
  }
}

}  // namespace perennial::map
