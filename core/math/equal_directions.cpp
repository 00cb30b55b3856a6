#include "math/equal_directions.h"

#include <cstdint>
#include <cstring>
#include <vector>

namespace brdfmap {

namespace {

struct Key {
  std::uint64_t x, y, z;
  bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
};

// splitmix64-style mixing of the three bit patterns.
std::uint64_t hash_of(const Key& k) {
  auto mix = [](std::uint64_t v) {
    v += 0x9e3779b97f4a7c15ull;
    v = (v ^ (v >> 30)) * 0xbf58476d1ce4e5b9ull;
    v = (v ^ (v >> 27)) * 0x94d049bb133111ebull;
    return v ^ (v >> 31);
  };
  return mix(k.x) ^ (mix(k.y) * 3) ^ (mix(k.z) * 7);
}

std::uint64_t bits(double v, SignedZeros zeros) {
  if (zeros == SignedZeros::equal && v == 0.0) v = 0.0;  // -0 and +0 alike
  std::uint64_t out;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

}  // namespace

DirectionGroups group_equal_directions(const std::vector<Vec3>& directions, SignedZeros zeros) {
  DirectionGroups out;
  out.group.resize(directions.size());
  // Open addressing with linear probing in a power-of-two table at most half full: one flat
  // array instead of a node per key (grouping runs in every closed-form fit and lobe-axis
  // search, on ~83,000 directions of a UTIA table).
  std::size_t capacity = 16;
  while (capacity < 2 * directions.size()) capacity *= 2;
  const std::size_t mask = capacity - 1;
  constexpr int kEmpty = -1;
  std::vector<int> slot_group(capacity, kEmpty);
  std::vector<Key> slot_key(capacity);
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const Vec3& d = directions[i];
    if (!(d.x == d.x && d.y == d.y && d.z == d.z)) {  // NaN: never equal to anything
      out.group[i] = out.count++;
      continue;
    }
    const Key key{bits(d.x, zeros), bits(d.y, zeros), bits(d.z, zeros)};
    std::size_t slot = static_cast<std::size_t>(hash_of(key)) & mask;
    while (slot_group[slot] != kEmpty && !(slot_key[slot] == key)) slot = (slot + 1) & mask;
    if (slot_group[slot] == kEmpty) {
      slot_group[slot] = out.count++;
      slot_key[slot] = key;
    }
    out.group[i] = slot_group[slot];
  }
  return out;
}

}  // namespace brdfmap
