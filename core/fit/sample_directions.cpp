// Distinct directions of the samples (sample_directions.h).
#include "fit/sample_directions.h"

#include "math/equal_directions.h"

namespace brdfmap {

DistinctDirections distinct_directions(const std::vector<PreparedSample>& samples, Vec3 PreparedSample::*direction) {
  std::vector<Vec3> all;
  all.reserve(samples.size());
  for (const PreparedSample& s : samples) all.push_back(s.*direction);
  // Bit for bit: g and p may tell -0 from +0 (an azimuth from atan2), so such directions are
  // kept apart.
  const DirectionGroups groups = group_equal_directions(all, SignedZeros::distinct);
  DistinctDirections out;
  out.directions.resize(static_cast<std::size_t>(groups.count));
  for (std::size_t i = 0; i < all.size(); ++i) out.directions[static_cast<std::size_t>(groups.group[i])] = all[i];
  out.of_sample = groups.group;
  return out;
}

SampleDirections sample_directions(const std::vector<PreparedSample>& samples) {
  SampleDirections out{distinct_directions(samples, &PreparedSample::k1),
                       distinct_directions(samples, &PreparedSample::k2),
                       distinct_directions(samples, &PreparedSample::h), {}};
  // The bit-identical groups' representatives folded (+0 == -0), in the order the groups first
  // appear: a folded group first appears with its earliest bit-identical group, so the folded
  // groups come numbered as group_equal_directions numbers them over all samples.
  const DirectionGroups folded = group_equal_directions(out.h.directions);
  out.h_folded.count = folded.count;
  out.h_folded.group.resize(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out.h_folded.group[i] = folded.group[static_cast<std::size_t>(out.h.of_sample[i])];
  }
  return out;
}

}  // namespace brdfmap
