#pragma once
// Points grouped by a 64-bit cell key, for the neighbour searches of scan_to_scan.cpp: built in one go
// from (key, value) pairs, then looked up. Flat arrays (a sorted pair list, the values by key, an open-
// addressing table of the keys) whose capacity is kept from one build to the next: a hash map of vectors
// made two allocations per occupied cell at every scan, thousands of small blocks scattered through the
// heap among the long-lived ones (build-map's heap grew with the drive; docs/map-generations.md).
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace perennial::matching {

class BucketIndex {
 public:
  /// Empties the index (capacity kept).
  void clear();
  /// Adds a value; values of one key come back in the order added, which must be increasing.
  void add(std::uint64_t key, std::uint32_t value) { pairs_.emplace_back(key, value); }
  /// Builds the lookup from what was added since clear().
  void finish();
  /// The values of `key`, in the order added (empty when none).
  [[nodiscard]] std::span<const std::uint32_t> find(std::uint64_t key) const;
  [[nodiscard]] bool empty() const { return keys_.empty(); }

 private:
  std::vector<std::pair<std::uint64_t, std::uint32_t>> pairs_;
  std::vector<std::uint32_t> values_;
  std::vector<std::uint64_t> keys_;   ///< distinct keys, sorted
  std::vector<std::uint32_t> begin_;  ///< values of keys_[i]: values_[begin_[i], begin_[i + 1])
  std::vector<std::uint32_t> table_;  ///< 1 + index into keys_, 0 = empty slot; a power of two long
  std::uint64_t mask_ = 0;
};

/// The slot of a key in a power-of-two table (a 64-bit mix: cell keys are two packed 32-bit indices).
inline std::uint64_t bucket_hash(std::uint64_t key) {
  key ^= key >> 33;
  key *= 0xff51afd7ed558ccdULL;
  key ^= key >> 33;
  key *= 0xc4ceb9fe1a85ec53ULL;
  key ^= key >> 33;
  return key;
}

}  // namespace perennial::matching
