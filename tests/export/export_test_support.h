// Known fitted models for the export tests: elliptical lobes, whose profile u = 1 - zeta^2 is
// exactly GGX (model/microfacet_density.h), and a bumpier one that GGX can only approximate.
#pragma once

#include "fit/fit_result.h"

namespace brdfmap::test {

/// An elliptical lobe with a bump-shaped profile (not GGX's).
inline DensityParameters elliptical_lobe(double alpha_x, double alpha_y, double phi0) {
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.rho_s = 1.0;
  lobe.alpha_x = alpha_x;
  lobe.alpha_y = alpha_y;
  lobe.phi0 = phi0;
  lobe.u = {{0.2, 0.5, 0.9, 0.5, 0.2}, -0.5, 0.25, 0.0};
  lobe.v = {{1.0}, -0.5, 1.0, 1.0};
  return lobe;
}

/// An elliptical lobe whose profile follows GGX's u = 1 - zeta^2 (a mixture of narrow
/// Gaussians with weights on that cap): the stand-in should then recover its axes.
inline DensityParameters ggx_profile_lobe(double alpha_x, double alpha_y, double phi0) {
  DensityParameters lobe = elliptical_lobe(alpha_x, alpha_y, phi0);
  lobe.u = {{}, -1.0, 0.1, 0.0};
  double sum = 0.0;
  for (int k = 1; k <= 19; ++k) {
    const double mean = -1.0 + 0.1 * k;
    lobe.u.weights.push_back(1.0 - mean * mean);
    sum += lobe.u.weights.back();
  }
  for (double& w : lobe.u.weights) w /= sum;
  return lobe;
}

inline FitParameters model_with(const DensityParameters& lobe, const Rgb& rho_d, const Rgb& r0) {
  FitParameters parameters;
  parameters.rho_d = rho_d;
  parameters.set_schlick(r0);
  parameters.lobes = {lobe};
  return parameters;
}

}  // namespace brdfmap::test
