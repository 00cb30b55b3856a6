// The distinct directions among the fit's samples. A measured table repeats its directions: a
// UTIA table's 82,944 samples have 241 distinct k1, as many k2 and about 29,000 distinct half
// vectors h. A function of one direction -- g(k) of the shadowing, p(h) of the density -- is
// therefore computed once per distinct direction and read per sample, which gives the same
// numbers as computing it per sample (the groups are bit-identical directions, signed zeros
// apart) in a fraction of the time.
#pragma once

#include <vector>

#include "fit/prepared_sample.h"
#include "math/conventions.h"
#include "math/equal_directions.h"

namespace brdfmap {

/// One direction of every sample, grouped.
struct DistinctDirections {
  std::vector<Vec3> directions;  ///< one per group, in order of first appearance
  std::vector<int> of_sample;    ///< the group of each sample

  /// f(direction) for every group.
  template <typename F>
  std::vector<double> evaluate(F&& f) const {
    std::vector<double> out(directions.size());
    for (std::size_t j = 0; j < directions.size(); ++j) out[j] = f(directions[j]);
    return out;
  }
};

/// The groups of `direction` (&PreparedSample::k1, k2 or h) over `samples`.
DistinctDirections distinct_directions(const std::vector<PreparedSample>& samples, Vec3 PreparedSample::*direction);

/// The three directions of the samples, grouped once per fit.
struct SampleDirections {
  DistinctDirections k1, k2, h;
  /// The half vectors grouped with +0 and -0 equal (group_equal_directions' default): the groups
  /// the closed form and the lobe-axis search bin by, derived from `h`'s.
  DirectionGroups h_folded;
};

SampleDirections sample_directions(const std::vector<PreparedSample>& samples);

}  // namespace brdfmap
