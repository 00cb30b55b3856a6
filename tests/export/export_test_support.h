// Known fitted models for the export tests: elliptical lobes, whose profile u = 1 - zeta^2 is
// exactly GGX (model/microfacet_density.h), and a bumpier one that GGX can only approximate.
#pragma once

#include "fit/fit_result.h"

namespace brdfmap::test {

/// An elliptical lobe; `exact_ggx` selects u = 1 - zeta^2 (sampled by a fine mixture).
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

inline FitParameters model_with(const DensityParameters& lobe, const Rgb& rho_d, const Rgb& r0) {
  FitParameters parameters;
  parameters.rho_d = rho_d;
  parameters.set_schlick(r0);
  parameters.lobes = {lobe};
  return parameters;
}

}  // namespace brdfmap::test
