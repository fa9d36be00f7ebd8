#include "perennial/map/tile_cache.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>

namespace perennial::map {

TileCache::TileCache(TileStore& store, TileCacheOptions options) : store_(store), options_(options) {
  if (options_.keep_scans < 0) throw std::invalid_argument("tile cache: keep_scans must be >= 0");
  if (options_.max_tiles < 1) throw std::invalid_argument("tile cache: max_tiles must be >= 1");
  if (options_.write_back) {
    store_.begin_update(TileStoreOptions{options_.wait_for_lock});
    updating_ = true;
  }
  uncaught_at_construction_ = std::uncaught_exceptions();
}

TileCache::~TileCache() {
  if (!updating_) return;
  try {
    if (std::uncaught_exceptions() > uncaught_at_construction_) {
      const bool pending =
          store_.staged_tiles() > 0 ||
          std::any_of(entries_.begin(), entries_.end(), [](const auto& e) { return e.second.dirty; });
      if (pending)
        spdlog::warn(
            "{}: the update was interrupted by an error: not committed (the map stays at generation {})",
            store_.directory().string(), store_.generation());
      store_.abandon();
    } else {
      flush();
    }
  } catch (const std::exception& e) {
    spdlog::error("tile cache: could not commit the map update (nothing of it is visible): {}", e.what());
    store_.abandon();
  }
  store_.end_update();
}

void TileCache::discard() {
  if (!updating_) return;
  store_.abandon();
  entries_.clear();  // tiles read back from the dropped files go too: the next require reads the map
}

Tile& TileCache::require(TileKey key) {
  auto it = entries_.find(key);
  if (it != entries_.end()) {
    ++stats_.hits;
    it->second.last_used = scan_;
    return it->second.tile;
  }
  std::optional<Tile> loaded = store_.load(key);  // throws on a corrupt tile: never replaced by a blank one
  if (loaded) {
    ++stats_.loads;
    spdlog::debug("tile ({}, {}) paged in from {}", key.x, key.y, store_.occupancy_path(key).string());
  } else {
    ++stats_.absent;
    loaded = Tile::unknown(key, store_.grid().cells_per_side());
    spdlog::debug("tile ({}, {}) not in the map: starts unknown", key.x, key.y);
  }
  auto [pos, inserted] = entries_.emplace(key, Entry{std::move(*loaded), scan_, false});
  (void)inserted;
  return pos->second.tile;
}

void TileCache::require_disc(Vec2 center, double radius) {
  for (const TileKey& key : store_.grid().tiles_in_disc(center, radius)) require(key);
}

const Tile* TileCache::find(TileKey key) const {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second.tile;
}

Tile* TileCache::find_mutable(TileKey key) {
  const auto it = entries_.find(key);
  return it == entries_.end() ? nullptr : &it->second.tile;
}

void TileCache::mark_dirty(TileKey key) {
  const auto it = entries_.find(key);
  if (it == entries_.end()) throw std::logic_error("tile cache: marking a tile dirty that is not in memory");
  it->second.dirty = true;
}

void TileCache::evict(std::unordered_map<TileKey, Entry, TileKeyHash>::iterator it, bool forced) {
  if (it->second.dirty && options_.write_back) {
    store_.stage_occupancy(it->second.tile);  // throws before erasing: a tile that cannot be written is kept
    ++stats_.write_backs;
    spdlog::debug("tile ({}, {}) paged out, staged for the next generation", it->first.x, it->first.y);
  }
  entries_.erase(it);
  ++stats_.evictions;
  if (forced) ++stats_.forced_evictions;
}

void TileCache::end_scan() {
  for (auto it = entries_.begin(); it != entries_.end();) {
    auto next = std::next(it);
    if (scan_ - it->second.last_used > static_cast<std::uint64_t>(options_.keep_scans)) evict(it, false);
    it = next;
  }
  while (entries_.size() > options_.max_tiles) {
    auto oldest = entries_.end();
    for (auto it = entries_.begin(); it != entries_.end(); ++it)
      if (it->second.last_used < scan_ &&
          (oldest == entries_.end() || it->second.last_used < oldest->second.last_used))
        oldest = it;
    if (oldest == entries_.end()) break;  // everything was used in this scan: the bound yields to correctness
    evict(oldest, true);
  }
  ++scan_;
}

void TileCache::flush() {
  if (!options_.write_back) return;
  std::uint64_t written = 0;
  for (auto& [key, entry] : entries_) {
    if (!entry.dirty) continue;
    store_.stage_occupancy(entry.tile);  // a new file; visible only at the commit below
    ++written;
  }
  store_.commit(commit_info_);  // all of the update or, if it throws, none of it
  for (auto& [key, entry] : entries_) entry.dirty = false;
  stats_.write_backs += written;
}

std::size_t TileCache::memory_bytes() const {
  std::size_t bytes = 0;
  for (const auto& [key, entry] : entries_) bytes += entry.tile.memory_bytes();
  return bytes;
}

std::vector<TileKey> TileCache::keys() const {
  std::vector<TileKey> k;
  k.reserve(entries_.size());
  for (const auto& [key, entry] : entries_) k.push_back(key);
  std::sort(k.begin(), k.end());
  return k;
}

}  // namespace perennial::map
