#include "math/equal_directions.h"

#include <cstdint>
#include <cstring>
#include <unordered_map>

namespace brdfmap {

namespace {

struct Key {
  std::uint64_t x, y, z;
  bool operator==(const Key& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct KeyHash {
  std::size_t operator()(const Key& k) const {
    // splitmix64-style mixing of the three bit patterns.
    auto mix = [](std::uint64_t v) {
      v += 0x9e3779b97f4a7c15ull;
      v = (v ^ (v >> 30)) * 0xbf58476d1ce4e5b9ull;
      v = (v ^ (v >> 27)) * 0x94d049bb133111ebull;
      return v ^ (v >> 31);
    };
    return static_cast<std::size_t>(mix(k.x) ^ (mix(k.y) * 3) ^ (mix(k.z) * 7));
  }
};

std::uint64_t bits(double v) {
  if (v == 0.0) v = 0.0;  // -0 and +0 alike
  std::uint64_t out;
  std::memcpy(&out, &v, sizeof out);
  return out;
}

}  // namespace

DirectionGroups group_equal_directions(const std::vector<Vec3>& directions) {
  DirectionGroups out;
  out.group.resize(directions.size());
  std::unordered_map<Key, int, KeyHash> seen;
  seen.reserve(directions.size());
  for (std::size_t i = 0; i < directions.size(); ++i) {
    const Vec3& d = directions[i];
    if (!(d.x == d.x && d.y == d.y && d.z == d.z)) {  // NaN: never equal to anything
      out.group[i] = out.count++;
      continue;
    }
    const auto inserted = seen.emplace(Key{bits(d.x), bits(d.y), bits(d.z)}, out.count);
    if (inserted.second) ++out.count;
    out.group[i] = inserted.first->second;
  }
  return out;
}

}  // namespace brdfmap
