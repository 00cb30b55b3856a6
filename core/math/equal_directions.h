// Groups of bit-identical directions. A measured table repeats half vectors: a reciprocal pair
// (k1, k2) and (k2, k1) has the same h, and every azimuth of normal incidence is the same
// direction (a UTIA table's 82,944 samples have about 29,000 distinct half vectors). Searches that
// re-bin every sample per trial (the lobe axes, the closed-form profile) bin each group once.
#pragma once

#include <vector>

#include "math/conventions.h"

namespace brdfmap {

struct DirectionGroups {
  std::vector<int> group;  ///< group of each input direction, numbered in order of first appearance
  int count = 0;           ///< number of groups
};

/// Whether +0 and -0 count as the same component.
enum class SignedZeros {
  equal,     ///< as the comparison operator has it (the searches that bin directions)
  distinct,  ///< bit for bit: any function of a direction gives one value per group
};

/// Groups `directions` by exact equality of their three components (+0 and -0 equal unless
/// `zeros` is distinct; NaN components are never equal, so such a direction stands alone).
DirectionGroups group_equal_directions(const std::vector<Vec3>& directions,
                                       SignedZeros zeros = SignedZeros::equal);

}  // namespace brdfmap
