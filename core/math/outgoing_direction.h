// direction_from_spherical for a table's outgoing directions, read sample by sample. A measured
// table repeats its outgoing directions at every incidence (a UTIA table: 288 of them for 82,944
// samples), though not one after the other as it repeats an incidence (math/incidence_direction.h):
// each direction is kept under the bits of its two angles, so its sines and cosines are computed
// once (bit for bit the same angles: the direction is then exactly the one computed per sample).
// Past kMaxKept distinct pairs of angles (a table that does not repeat them) the rest are
// computed per sample.
#pragma once

#include <cstdint>
#include <cstring>
#include <vector>

#include "math/conventions.h"

namespace brdfmap {

class OutgoingDirection {
 public:
  /// direction_from_spherical(theta, phi).
  Vec3 at(double theta, double phi) {
    const std::uint64_t theta_bits = bits_of(theta), phi_bits = bits_of(phi);
    if (slots_.empty()) slots_.resize(kInitialSlots);
    std::size_t mask = slots_.size() - 1;
    std::size_t i = hash(theta_bits, phi_bits) & mask;
    while (slots_[i].used) {
      if (slots_[i].theta_bits == theta_bits && slots_[i].phi_bits == phi_bits) return slots_[i].direction;
      i = (i + 1) & mask;
    }
    const Vec3 direction = direction_from_spherical(theta, phi);
    if (kept_ >= kMaxKept) return direction;
    slots_[i] = {theta_bits, phi_bits, direction, true};
    ++kept_;
    // At most half full: the probes stay short.
    if (2 * kept_ > slots_.size()) grow();
    return direction;
  }

 private:
  static constexpr std::size_t kInitialSlots = 1024;
  static constexpr std::size_t kMaxKept = 1 << 16;

  struct Slot {
    std::uint64_t theta_bits = 0, phi_bits = 0;
    Vec3 direction{};
    bool used = false;
  };

  static std::uint64_t bits_of(double x) {
    std::uint64_t bits;
    std::memcpy(&bits, &x, sizeof bits);
    return bits;
  }
  static std::size_t hash(std::uint64_t a, std::uint64_t b) {
    const std::uint64_t h = (a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full);
    return static_cast<std::size_t>(h ^ (h >> 29));
  }

  void grow() {
    std::vector<Slot> old(2 * slots_.size());
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (const Slot& s : old) {
      if (!s.used) continue;
      std::size_t i = hash(s.theta_bits, s.phi_bits) & mask;
      while (slots_[i].used) i = (i + 1) & mask;
      slots_[i] = s;
    }
  }

  std::vector<Slot> slots_;
  std::size_t kept_ = 0;
};

}  // namespace brdfmap
