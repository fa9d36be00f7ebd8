#pragma once
// The tiles around the car, paged in from the tile store (paper section V): the tiles covering the
// scan's disc are loaded at every scan and kept at least `keep_scans` scans after their last use; memory
// is bounded by `max_tiles` (least recently used first); modified tiles are written back on eviction and
// on flush (the occupancy layer only: a drive never changes the mask). Tiles that do not exist on disk read
// as unknown and are created on their first write.
//
// With write_back the cache is the map's one writer: it takes the map's writer lock when it is made and
// holds it until it is destroyed. Written-back tiles are staged (new files, invisible to other readers);
// flush() commits them all as one new generation of the map (TileStore::commit). A cache destroyed by an
// exception (a drive failing late) commits nothing.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "perennial/map/tile_store.hpp"

namespace perennial::map {

struct TileCacheOptions {
  int keep_scans = 20;         ///< a tile stays at least this many scans after its last use
  std::size_t max_tiles = 64;  ///< memory bound (64 tiles of 300x300 with mask ~ 11.5 MB)
  bool write_back = true;      ///< false: modified tiles are dropped on eviction (read-only runs)
  bool wait_for_lock = false;  ///< write_back: wait for another writer of the map instead of failing
};

struct TileCacheStats {
  std::uint64_t loads = 0;   ///< tiles read from disk
  std::uint64_t hits = 0;    ///< requests served from memory
  std::uint64_t absent = 0;  ///< requests for tiles that do not exist on disk (unknown)
  std::uint64_t evictions = 0;
  std::uint64_t forced_evictions = 0;  ///< evicted before keep_scans because of max_tiles
  std::uint64_t write_backs = 0;
};

class TileCache {
 public:
  /// With write_back, takes the map's writer lock (MapLockedError naming the other process's pid if it
  /// is held and wait_for_lock is false) and reads the map's current HEAD.
  TileCache(TileStore& store, TileCacheOptions options = {});
  /// Commits dirty tiles (errors are logged, never thrown from a destructor: call flush() to see them),
  /// except when destroyed by an exception: then the update is dropped. Releases the lock.
  ~TileCache();
  TileCache(const TileCache&) = delete;
  TileCache& operator=(const TileCache&) = delete;

  [[nodiscard]] const TileGrid& grid() const { return store_.grid(); }
  [[nodiscard]] TileStore& store() { return store_; }

  /// Loads (or touches) every tile intersecting the disc; they count as used in the current scan.
  void require_disc(Vec2 center, double radius);
  /// Loads (or touches) one tile.
  Tile& require(TileKey key);
  /// The tile if it is in memory.
  [[nodiscard]] const Tile* find(TileKey key) const;
  [[nodiscard]] Tile* find_mutable(TileKey key);
  /// Records that a tile in memory was modified and must be written back.
  void mark_dirty(TileKey key);

  /// Ends the current scan: evicts tiles unused for more than keep_scans scans, then the least recently
  /// used ones (not used in this scan) while more than max_tiles are held.
  void end_scan();
  /// Writes every modified tile to the store and commits them, with the tiles written back on eviction,
  /// as one generation (all of them or, on failure, none); they stay in memory.
  void flush();
  /// Drops the update: no tile written since the last flush becomes visible; the cache is emptied.
  void discard();
  /// What the next commit records (perennial map log): the drive and the update mode.
  void set_commit_info(CommitInfo info) { commit_info_ = std::move(info); }
  /// The generation the last flush committed (or the map's generation if nothing was committed).
  [[nodiscard]] std::int64_t generation() const { return store_.generation(); }

  [[nodiscard]] const TileCacheStats& stats() const { return stats_; }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }
  [[nodiscard]] std::size_t memory_bytes() const;
  [[nodiscard]] std::uint64_t scan() const { return scan_; }
  [[nodiscard]] std::vector<TileKey> keys() const;

 private:
  struct Entry {
    Tile tile;
    std::uint64_t last_used = 0;
    bool dirty = false;
  };
  void evict(std::unordered_map<TileKey, Entry, TileKeyHash>::iterator it, bool forced);

  TileStore& store_;
  TileCacheOptions options_;
  std::unordered_map<TileKey, Entry, TileKeyHash> entries_;
  std::uint64_t scan_ = 0;
  TileCacheStats stats_;
  CommitInfo commit_info_;
  bool updating_ = false;
  int uncaught_at_construction_ = 0;
};

}  // namespace perennial::map
