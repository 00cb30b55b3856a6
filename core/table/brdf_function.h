// BrdfFunction: anything that can be evaluated as a BRDF at a pair of directions.
#pragma once

#include <cstddef>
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

  /// f_r(k1[i], k2) into values[i] for i < count: one view direction, many light directions
  /// (a rendered pixel). Returns false as soon as one value is std::nullopt (values is then
  /// partly written). Each value equals evaluate(k1[i], k2) exactly; an implementation
  /// overrides this to do the work that depends on k2 alone once instead of once per light.
  /// Thread-safe like evaluate().
  virtual bool evaluate_view(const Vec3& k2, const Vec3* k1, std::size_t count,
                             Rgb* values) const {
    for (std::size_t i = 0; i < count; ++i) {
      const std::optional<Rgb> value = evaluate(k1[i], k2);
      if (!value) return false;
      values[i] = *value;
    }
    return true;
  }
};

}  // namespace brdfmap
