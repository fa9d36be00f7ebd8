#pragma once
// The writer lock of a map folder: flock(LOCK_EX) on MAP/.lock, which holds the pid of the writer. One
// writer at a time (a drive's update, a commit, a rollback, a prune, a mask write); readers take no lock and
// are never blocked. The lock is re-entrant within a process (a second acquire of the same map returns the
// lock already held) and is released by the kernel when the process dies, kill -9 included.
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

namespace perennial::map {

/// Another process holds the map's writer lock (and the caller asked not to wait).
class MapLockedError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class MapLock {
 public:
  /// Takes the writer lock of the map folder `dir`. With `wait` false a lock held by another process is
  /// a MapLockedError at once: "MAP: another process (pid N) is updating this map; wait for it or use
  /// --wait"; with `wait` true the call blocks until the other writer is done.
  static std::shared_ptr<MapLock> acquire(const std::filesystem::path& dir, bool wait = false);
  /// True when this process holds the lock of `dir`.
  static bool held_by_this_process(const std::filesystem::path& dir);

  ~MapLock();
  MapLock(const MapLock&) = delete;
  MapLock& operator=(const MapLock&) = delete;

 private:
  MapLock(std::string key, int fd, int pid) : key_(std::move(key)), fd_(fd), pid_(pid) {}
  std::string key_;
  int fd_ = -1;
  int pid_ = 0;
};

}  // namespace perennial::map
