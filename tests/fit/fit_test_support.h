// Shared helpers of the fit tests: known model parameters and direction sets.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "fit/fit_result.h"
#include "math/conventions.h"

namespace brdfmap::test {

/// A constrained mixture with bump-shaped weights (centre `peak` in component units).
inline MixtureParameters bump_mixture(int count, double offset, double spacing, double peak,
                                      double width, double period = 0.0) {
  MixtureParameters m;
  m.offset = offset;
  m.spacing = spacing;
  m.period = period;
  double sum = 0.0;
  for (int k = 1; k <= count; ++k) {
    const double z = (k - peak) / width;
    m.weights.push_back(std::exp(-0.5 * z * z) + 1e-4);
    sum += m.weights.back();
  }
  for (double& w : m.weights) w /= sum;
  return m;
}

/// A model-family BRDF in the disk form: an anisotropic glossy lobe, R_s 0.05, rho_d 0.1.
inline FitParameters disk_model_parameters() {
  FitParameters p;
  p.rho_d = {0.10, 0.08, 0.05};
  p.set_schlick({0.05, 0.05, 0.05});
  DensityParameters lobe;
  lobe.form = DensityForm::projected_disk;
  lobe.rho_s = 1.0;
  lobe.phi0 = 0.4;
  lobe.u = bump_mixture(16, -0.85, 0.1, 8.5, 2.0);
  lobe.v = bump_mixture(16, -0.68, 0.08, 8.5, 1.2);
  p.lobes = {lobe};
  return p;
}

/// A model-family BRDF in the paper's separable form.
inline FitParameters separable_model_parameters() {
  FitParameters p;
  p.rho_d = {0.10, 0.08, 0.05};
  p.set_schlick({0.05, 0.05, 0.05});
  DensityParameters lobe;
  lobe.form = DensityForm::separable;
  lobe.rho_s = 1.0;
  lobe.u = bump_mixture(16, -0.1, 0.07, 2.0, 2.5);
  lobe.v = bump_mixture(16, -0.2, kTwoPi / 16, 4.0, 3.0, kTwoPi);
  p.lobes = {lobe};
  return p;
}

/// Random unit directions on the upper hemisphere (fixed seed), including near-grazing ones.
inline std::vector<Vec3> random_directions(int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Vec3> out;
  for (int i = 0; i < count; ++i) {
    const double z = i % 10 == 0 ? 1e-4 + 0.01 * uniform(rng) : uniform(rng);
    const double phi = kTwoPi * uniform(rng);
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.push_back({r * std::cos(phi), r * std::sin(phi), z});
  }
  return out;
}

}  // namespace brdfmap::test
