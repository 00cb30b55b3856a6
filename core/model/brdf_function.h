// BrdfFunction: anything that can be evaluated as a BRDF at a pair of directions.
#pragma once

#include <optional>

#include "math/conventions.h"

namespace brdfmap {

/// A BRDF f_r(k1, k2) in the local frame (core/math/conventions.h): k1 to the light, k2 to the
/// viewer, both unit vectors with z > 0 on the reflection hemisphere. Implementations are
/// analytic models (GGX, Ward), fitted models, and the measured-table interpolator.
class BrdfFunction {
 public:
  virtual ~BrdfFunction() = default;

  /// f_r per channel (1/sr), or std::nullopt where the function has no data (a measured
  /// table outside its domain). Never returns NaN or Inf. Thread-safe for concurrent calls.
  virtual std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const = 0;
};

}  // namespace brdfmap
