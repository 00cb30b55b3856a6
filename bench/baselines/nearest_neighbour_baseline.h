// Nearest-neighbour baseline (issue 10): the value of the closest observed sample, with no
// model and no interpolation. Works on any table, gridded or scattered.
//
// Distance between direction pairs (k1, k2) and (a1, a2), unit vectors in the local frame:
//   d^2 = |k1 - a1|^2 + |k2 - a2|^2
// and, with `reciprocal` (the default), also the swapped pair: min(d^2, |k1 - a2|^2 +
// |k2 - a1|^2), since a BRDF is reciprocal and a measured (a1, a2) also measures (a2, a1).
// Chord distances on the sphere are used (rather than angles) so that theta = 0 has no
// special azimuth. Ties go to the sample listed first. Brute force, O(observed) per query.
#pragma once

#include <vector>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// The nearest observed sample's value as a BrdfFunction.
class NearestNeighbourBrdf final : public BrdfFunction {
 public:
  /// Keeps the observed samples of `table` with finite values (a monochrome table is expanded
  /// to three equal channels). Throws InvalidArgument when there is none.
  explicit NearestNeighbourBrdf(const BrdfTable& table, bool reciprocal = true);

  /// The value of the nearest observed sample (never std::nullopt).
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;

  std::size_t sample_count() const { return samples_.size(); }

 private:
  struct Sample {
    Vec3 k1, k2;
    Rgb value;
  };
  std::vector<Sample> samples_;
  bool reciprocal_ = true;
};

}  // namespace brdfmap::bench
