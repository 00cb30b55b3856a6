// Small BrdfFunction helpers for the render tests.
#pragma once

#include <cmath>
#include <optional>
#include <stdexcept>

#include "math/conventions.h"
#include "table/brdf_function.h"

namespace brdfmap::test {

/// Wraps a BRDF and removes every direction pair with theta_i or theta_o above a cut-off, the
/// way a UTIA table has no data above 75 degrees. Stand-in for the measured-table interpolator.
class ThetaCutoffBrdf final : public BrdfFunction {
 public:
  ThetaCutoffBrdf(const BrdfFunction& inner, double cutoff_radians)
      : inner_(inner), cos_cutoff_(std::cos(cutoff_radians)) {}
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override {
    if (k1.z < cos_cutoff_ || k2.z < cos_cutoff_) return std::nullopt;
    return inner_.evaluate(k1, k2);
  }

 private:
  const BrdfFunction& inner_;
  double cos_cutoff_;
};

/// Throws from evaluate: checks that renderer threads propagate exceptions.
class ThrowingBrdf final : public BrdfFunction {
 public:
  std::optional<Rgb> evaluate(const Vec3&, const Vec3&) const override {
    throw std::runtime_error("evaluation failed on purpose");
  }
};

}  // namespace brdfmap::test
