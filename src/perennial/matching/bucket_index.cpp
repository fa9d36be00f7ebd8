#include "perennial/matching/bucket_index.hpp"

#include <algorithm>
#include <bit>

namespace perennial::matching {

void BucketIndex::clear() {
  pairs_.clear();
  values_.clear();
  keys_.clear();
  begin_.clear();
  table_.clear();
  mask_ = 0;
}

void BucketIndex::finish() {
  // Values are added in increasing order, so sorting the pairs whole keeps each key's values in the
  // order they were added (what a stable sort by key would give, without its temporary buffer).
  std::sort(pairs_.begin(), pairs_.end());
  values_.clear();
  keys_.clear();
  begin_.clear();
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    if (i == 0 || pairs_[i].first != pairs_[i - 1].first) {
      keys_.push_back(pairs_[i].first);
      begin_.push_back(static_cast<std::uint32_t>(values_.size()));
    }
    values_.push_back(pairs_[i].second);
  }
  begin_.push_back(static_cast<std::uint32_t>(values_.size()));
  const std::size_t slots = std::bit_ceil(std::max<std::size_t>(2 * keys_.size(), 16));
  table_.assign(slots, 0);
  mask_ = slots - 1;
  for (std::size_t k = 0; k < keys_.size(); ++k) {
    std::uint64_t s = bucket_hash(keys_[k]) & mask_;
    while (table_[s] != 0) s = (s + 1) & mask_;
    table_[s] = static_cast<std::uint32_t>(k + 1);
  }
}

std::span<const std::uint32_t> BucketIndex::find(std::uint64_t key) const {
  if (keys_.empty()) return {};
  for (std::uint64_t s = bucket_hash(key) & mask_; table_[s] != 0; s = (s + 1) & mask_) {
    const std::uint32_t k = table_[s] - 1;
    if (keys_[k] == key) return {values_.data() + begin_[k], values_.data() + begin_[k + 1]};
  }
  return {};
}

}  // namespace perennial::matching
