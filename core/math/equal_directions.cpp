#include "math/equal_directions.h"

#include <cstdint>
#include <algorithm>
#include <cstring>
#include <vector>

namespace brdfmap {

namespace {

struct Key {
  std::uint64_t x, y, z;
  bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
};

// Multiplicative mixing of the three bit patterns (odd 64-bit constants), the high bits taken by
// the table: cheap enough to run once per sample, and the directions' low mantissa bits, which
// differ between neighbouring directions, reach the high bits through the products.
std::uint64_t hash_of(const Key& k) {
  const std::uint64_t h = (k.x * 0x9e3779b97f4a7c15ull) ^ (k.y * 0xc2b2ae3d27d4eb4full) ^ (k.z * 0x165667b19e3779f9ull);
  return h ^ (h >> 29);
}

std::uint64_t bits(double v, SignedZeros zeros) {
  if (zeros == SignedZeros::equal && v == 0.0) v = 0.0;  // -0 and +0 alike
  std::uint64_t out;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

/// Open addressing with linear probing in a power-of-two table kept at most a quarter full: one
/// flat array of slots instead of a node per key, grown with the groups (not sized by the
/// directions), so the 241 distinct directions of a UTIA table's 82,944 samples stay in a table
/// that fits the first-level cache. A slot holds only the index of its key (the keys and their
/// groups are kept in insertion order beside it): the ~58,000 half vectors of a UTIA table take
/// a 1 MB table of slots and 1.6 MB of keys, where slots holding the keys took 8 MB (and 12 MB
/// while the table grew), memory every fit touched for the first time and paid in page faults.
class GroupTable {
 public:
  /// The group of `key`, a new one (numbered `next`) when the key is new.
  int find_or_insert(const Key& key, int next) {
    if (4 * (keys_.size() + 1) > slots_.size()) grow();
    int& slot = slots_[slot_of(key)];
    if (slot == kEmpty) {
      slot = static_cast<int>(keys_.size());
      keys_.push_back(key);
      groups_.push_back(next);
    }
    return groups_[static_cast<std::size_t>(slot)];
  }

 private:
  static constexpr int kEmpty = -1;

  std::size_t slot_of(const Key& key) const {
    const std::size_t mask = slots_.size() - 1;
    std::size_t slot = static_cast<std::size_t>(hash_of(key) >> shift_) & mask;
    while (slots_[slot] != kEmpty && !(keys_[static_cast<std::size_t>(slots_[slot])] == key)) slot = (slot + 1) & mask;
    return slot;
  }

  void grow() {
    slots_.assign(std::max<std::size_t>(1024, 2 * slots_.size()), kEmpty);
    shift_ = 64;
    for (std::size_t size = slots_.size(); size > 1; size /= 2) --shift_;
    for (std::size_t k = 0; k < keys_.size(); ++k) slots_[slot_of(keys_[k])] = static_cast<int>(k);
  }

  std::vector<int> slots_;        ///< index into keys_ and groups_, or kEmpty
  std::vector<Key> keys_;         ///< in order of insertion
  std::vector<int> groups_;       ///< the group of each key
  int shift_ = 0;  ///< the hash's top log2(slots) bits index the table
};

}  // namespace

DirectionGroups group_equal_directions(const std::vector<Vec3>& directions, SignedZeros zeros) {
  DirectionGroups out;
  out.group.resize(directions.size());
  GroupTable table;
  Key previous{};
  int previous_group = -1;
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const Vec3& d = directions[i];
    if (!(d.x == d.x && d.y == d.y && d.z == d.z)) {  // NaN: never equal to anything
      out.group[i] = out.count++;
      continue;
    }
    const Key key{bits(d.x, zeros), bits(d.y, zeros), bits(d.z, zeros)};
    // Tables repeat a direction in runs (the incidence of a row of outgoing directions): the
    // previous direction's group needs no lookup.
    if (previous_group >= 0 && key == previous) {
      out.group[i] = previous_group;
      continue;
    }
    const int group = table.find_or_insert(key, out.count);
    previous = key;
    previous_group = group;
    if (group == out.count) ++out.count;
    out.group[i] = group;
  }
  return out;
}

}  // namespace brdfmap
