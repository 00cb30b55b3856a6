// Two doubles added and multiplied lane by lane in one instruction (a 128-bit vector: SSE2 on
// x86-64, NEON on AArch64; GCC and Clang vector extensions). Each lane is rounded as the scalar
// operation would round it, so a sum kept in a lane is bit for bit the scalar sum, added in the
// same order: long runs of independent sums (the closed-form fit's eleven per bin) take fewer
// instructions (one multiply and one add per pair of sums).
#pragma once

#include <cstring>

namespace brdfmap {

using DoublePair = double __attribute__((vector_size(16)));

/// The pair at `from` (two consecutive doubles, any alignment).
inline DoublePair load_pair(const double* from) {
  DoublePair v;
  std::memcpy(&v, from, sizeof v);
  return v;
}

/// Writes the pair to `to` (two consecutive doubles, any alignment).
inline void store_pair(double* to, DoublePair v) { std::memcpy(to, &v, sizeof v); }

}  // namespace brdfmap
